//! Scene descriptions in AMBF's description-file format (ADF YAML).
