# Launch file (AMBF's launch.yaml form): the ADF files of one scene, relative to this file.
multibody configs:
  - ../bodies/cloth.yaml
  - ../psm/probe_psm.yaml
