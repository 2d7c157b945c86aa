# Fig. 12: the four-drone cross flight over its three obstacle layouts (seeds 1-3).
name: cross4
scenario: ../scenarios/cross4.yaml
seeds: {first: 1, count: 3}
variants:
  - {name: mpcde}
