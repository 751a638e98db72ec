# The paper's protocol (scenarios/paper.yaml) reduced for tests/test_portable.py: every part
# of it (the five feedback bases, the four selectors, the nearest fallback, the context-aware
# explanation, the comparators, the baseline) on 2 repetitions of 24 trials and an 8-trial
# comparators' campaign, small enough to run in plain Python (TRUST_PURE_PYTHON=1) on one
# core in well under a minute. Paths are relative to this file.
#
# Its runs reach every arc (pair of consecutive lines) of trustcli/sim's code that a 40-trial
# campaign with them reached, traced line by line in plain Python (2,122 at 5651e38; a
# tracer over run_trial with sys.settrace, per trial). The rarest come from
# the evaluation's trials (a contact beginning with another in one step: trial 20; an object
# wholly behind the robot: trial 22), which is why the trials stay at 24; beyond the first
# run's one-time set-up, the campaign's trials reach none of their own (none of trials 8-39
# reached one), so 8 fit the comparators as every variant needs.
kind: experiment
schema_version: 1
name: portable
scenario: ../../scenarios/patrol.yaml
operators: [speed-focused, detection-focused]
trustworthy: 5.0
untrustworthy: -5.0
weights: uniform
case_base: ../../casebases/patrol-random.yaml
feedback_bases:
  rule-of-thumb: ../../casebases/rule-of-thumb-feedback.yaml
  expert: ../../casebases/expert-feedback.yaml
  learned: ../../casebases/learned-feedback.yaml
  learned-100: ../../casebases/learned-feedback-100.yaml
  learned-400: ../../casebases/learned-feedback-400.yaml
selectors: [highest-count, highest-group-count, mean-group-count, random]
fallbacks: {learned: nearest}
context: {cases: ../../casebases/patrol-random-feedback.jsonl, k: 10}
comparators: {seed: 7001, trials: 8}
baseline: true
trials: 24
repetitions: 2
seed: 2017
