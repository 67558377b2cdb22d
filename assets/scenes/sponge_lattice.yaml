# Launch file (AMBF's launch.yaml form): the ADF files of one scene, relative to this file.
multibody configs:
  - ../world/table.yaml
  - ../bodies/sponge_lattice_9x9x5.yaml
  - ../psm/probe_psm.yaml
