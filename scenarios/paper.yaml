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
  rule-of-thumb: ../casebases/rule-of-thumb-feedback.yaml
  expert: ../casebases/expert-feedback.yaml
  learned: ../casebases/learned-feedback.yaml
  # The learning-budget curve (`make budget`): feedback learned from 100- and 400-case
  # campaigns, seeds 2100 and 2400.
  learned-100: ../casebases/learned-feedback-100.yaml
  learned-400: ../casebases/learned-feedback-400.yaml
selectors: [highest-count, highest-group-count, mean-group-count, random]
# Beyond the paper (docs/evaluation.md): the learned base's variants again with the
# nearest-relationship fallback; the context-aware explanation over the Patrol Random
# sessions' feedback cases (k fixed at 10 before any result was seen); the comparators,
# fitted on 4000 trials of their own seed.
fallbacks: {learned: nearest}
context: {cases: ../casebases/patrol-random-feedback.jsonl, k: 10}
comparators: {seed: 7001, trials: 4000}
baseline: true
trials: 1000
repetitions: 25
seed: 2017
# The paper's figures (§5.3, on eBotworks), shown beside ours: its expert base, and its best
# learned selectors (Highest Count and the two group selectors; not Random).
reference:
  expert: {most_common: 75, matched_one: 91, source: "Floyd & Aha, §5.3"}
  learned: {most_common: 61, matched_one: 81, source: "Floyd & Aha, §5.3 (best selectors)"}
