# The paper's evaluation protocol (Floyd & Aha, §5.2): 25 repetitions of 1000 trials, each trial
# a random initial behavior watched by one of the two operators (alternating), adapted once
# from E_past = {<B_init, t>} with the 25-case Patrol Random base when found untrustworthy,
# and explained by every variant. `trials` counts every trial started; trustworthy ones are
# set aside and counted (docs/evaluation.md).
kind: experiment
schema_version: 1
name: paper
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
baseline: true
trials: 1000
repetitions: 25
seed: 2017
# The paper's figures (§5.3, on eBotworks), shown beside ours: its expert base, and its best
# learned selectors (Highest Count and the two group selectors; not Random).
reference:
  expert: {most_common: 75, matched_one: 91, source: "Floyd & Aha, §5.3"}
  learned: {most_common: 61, matched_one: 81, source: "Floyd & Aha, §5.3 (best selectors)"}
