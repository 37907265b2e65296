testbed: models/fss_marsman_nominal.yaml
duration: 1
