# A small version of scenarios/paper.yaml, for `make demo` and a first look: 5 repetitions of
# 60 trials, the same protocol otherwise.
kind: experiment
schema_version: 1
name: quick
scenario: patrol.yaml
operators: [speed-focused, detection-focused]
trustworthy: 5.0
untrustworthy: -5.0
weights: uniform
case_base: ../casebases/patrol-random.yaml
feedback_bases:
  expert: ../casebases/expert-feedback.yaml
  learned: ../casebases/learned-feedback.yaml
selectors: [highest-count, highest-group-count, mean-group-count, random]
# The comparators, fitted on 300 trials of their own seed (scenarios/paper.yaml uses 4000).
comparators: {seed: 7001, trials: 300}
baseline: true
trials: 60
repetitions: 5
seed: 2017
