//! Triangle meshes: loading (STL, OBJ, 3DS), welding duplicate vertices, validation.
