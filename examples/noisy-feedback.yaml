# A small hand-written feedback base with what a learned one has and the expert's has not:
# synonyms of one type, and more than one feedback for a relationship, one of them erroneous.
# For R = '>=<>' (speed fell, scan_time rose, scan_distance fell) the selectors disagree:
#   highest-count        -> "that was a threat!"  (the largest single count, 4)
#   highest-group-count  -> missed-object         (3 + 2 = 5 over the two synonyms)
#   mean-group-count     -> false-negative        (mean 4 against 2.5)
#   random               -> any of the four, one in four each
kind: feedback-base
schema_version: 1
scenario: patrol
components: [speed, padding, scan_time, scan_distance]
relationships:
- {feedback: "that was a threat!", category: false-negative, relationship: '>=<>', count: 4}
- {feedback: "you missed one!", category: missed-object, relationship: '>=<>', count: 3}
- {feedback: there was another object back there, category: missed-object, relationship: '>=<>', count: 2}
- {feedback: be careful, category: safety, relationship: '>=<>', count: 1}
- {feedback: speed up, category: speed, relationship: '<===', count: 6}
- {feedback: go faster, category: speed, relationship: '<===', count: 5}
- {feedback: watch out for obstacles, category: safety, relationship: '=<==', count: 2}
