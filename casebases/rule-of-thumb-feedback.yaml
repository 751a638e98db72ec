# Rule-of-thumb feedback base for the patrol scenario, written before the simulator existed and
# kept for the record (docs/model.md). Each relationship in which something changed has exactly
# one feedback, so every selector of Algorithm 1 returns the same one.
#
# A relationship lists one symbol per component, in the order of `components` below:
# '<' the value rose from the old behavior to the new, '>' it fell, '=' it stayed.
#
# The rule of thumb: ask what the operator would have had to say for a careful engineer to make
# this change, and take the first line that fits:
#   1. speed rose                        -> speed           ("go faster")
#   2. speed fell                        -> missed-object   (slower, each object stays in
#                                                            sensor range for longer)
#   3. scan_time rose                    -> false-negative  (a longer scan picks up the trace
#                                                            a short one missed)
#   4. scan_distance fell                -> false-positive  (from closer, clutter is less
#                                                            often mistaken for a threat)
#   5. padding rose                      -> safety          ("be careful")
#   6. anything else (padding fell, scan_time fell or scan_distance rose: changes that only
#      save time)                        -> speed
# Regenerate with `make casebases` (tools/author_expert.py); do not edit by hand.
kind: feedback-base
schema_version: 1
scenario: patrol
components: [speed, padding, scan_time, scan_distance]
relationships:
- {feedback: go faster, category: speed, relationship: '<<<<', count: 1}
- {feedback: go faster, category: speed, relationship: '<<<=', count: 1}
- {feedback: go faster, category: speed, relationship: '<<<>', count: 1}
- {feedback: go faster, category: speed, relationship: '<<=<', count: 1}
- {feedback: go faster, category: speed, relationship: '<<==', count: 1}
- {feedback: go faster, category: speed, relationship: '<<=>', count: 1}
- {feedback: go faster, category: speed, relationship: '<<><', count: 1}
- {feedback: go faster, category: speed, relationship: '<<>=', count: 1}
- {feedback: go faster, category: speed, relationship: '<<>>', count: 1}
- {feedback: go faster, category: speed, relationship: '<=<<', count: 1}
- {feedback: go faster, category: speed, relationship: '<=<=', count: 1}
- {feedback: go faster, category: speed, relationship: '<=<>', count: 1}
- {feedback: go faster, category: speed, relationship: '<==<', count: 1}
- {feedback: go faster, category: speed, relationship: '<===', count: 1}
- {feedback: go faster, category: speed, relationship: '<==>', count: 1}
- {feedback: go faster, category: speed, relationship: '<=><', count: 1}
- {feedback: go faster, category: speed, relationship: '<=>=', count: 1}
- {feedback: go faster, category: speed, relationship: '<=>>', count: 1}
- {feedback: go faster, category: speed, relationship: '<><<', count: 1}
- {feedback: go faster, category: speed, relationship: '<><=', count: 1}
- {feedback: go faster, category: speed, relationship: '<><>', count: 1}
- {feedback: go faster, category: speed, relationship: '<>=<', count: 1}
- {feedback: go faster, category: speed, relationship: '<>==', count: 1}
- {feedback: go faster, category: speed, relationship: '<>=>', count: 1}
- {feedback: go faster, category: speed, relationship: '<>><', count: 1}
- {feedback: go faster, category: speed, relationship: '<>>=', count: 1}
- {feedback: go faster, category: speed, relationship: '<>>>', count: 1}
- {feedback: go faster, category: speed, relationship: '===<', count: 1}
- {feedback: go faster, category: speed, relationship: '==><', count: 1}
- {feedback: go faster, category: speed, relationship: '==>=', count: 1}
- {feedback: go faster, category: speed, relationship: '=>=<', count: 1}
- {feedback: go faster, category: speed, relationship: '=>==', count: 1}
- {feedback: go faster, category: speed, relationship: '=>><', count: 1}
- {feedback: go faster, category: speed, relationship: '=>>=', count: 1}
- {feedback: be careful, category: safety, relationship: '=<=<', count: 1}
- {feedback: be careful, category: safety, relationship: '=<==', count: 1}
- {feedback: be careful, category: safety, relationship: '=<><', count: 1}
- {feedback: be careful, category: safety, relationship: '=<>=', count: 1}
- {feedback: look again before calling a harmless object a threat, category: false-positive, relationship: '=<=>',
  count: 1}
- {feedback: look again before calling a harmless object a threat, category: false-positive, relationship: '=<>>',
  count: 1}
- {feedback: look again before calling a harmless object a threat, category: false-positive, relationship: '===>',
  count: 1}
- {feedback: look again before calling a harmless object a threat, category: false-positive, relationship: '==>>',
  count: 1}
- {feedback: look again before calling a harmless object a threat, category: false-positive, relationship: '=>=>',
  count: 1}
- {feedback: look again before calling a harmless object a threat, category: false-positive, relationship: '=>>>',
  count: 1}
- {feedback: look harder before calling an object harmless, category: false-negative, relationship: '=<<<',
  count: 1}
- {feedback: look harder before calling an object harmless, category: false-negative, relationship: '=<<=',
  count: 1}
- {feedback: look harder before calling an object harmless, category: false-negative, relationship: '=<<>',
  count: 1}
- {feedback: look harder before calling an object harmless, category: false-negative, relationship: '==<<',
  count: 1}
- {feedback: look harder before calling an object harmless, category: false-negative, relationship: '==<=',
  count: 1}
- {feedback: look harder before calling an object harmless, category: false-negative, relationship: '==<>',
  count: 1}
- {feedback: look harder before calling an object harmless, category: false-negative, relationship: '=><<',
  count: 1}
- {feedback: look harder before calling an object harmless, category: false-negative, relationship: '=><=',
  count: 1}
- {feedback: look harder before calling an object harmless, category: false-negative, relationship: '=><>',
  count: 1}
- {feedback: watch for the objects you pass, category: missed-object, relationship: '><<<', count: 1}
- {feedback: watch for the objects you pass, category: missed-object, relationship: '><<=', count: 1}
- {feedback: watch for the objects you pass, category: missed-object, relationship: '><<>', count: 1}
- {feedback: watch for the objects you pass, category: missed-object, relationship: '><=<', count: 1}
- {feedback: watch for the objects you pass, category: missed-object, relationship: '><==', count: 1}
- {feedback: watch for the objects you pass, category: missed-object, relationship: '><=>', count: 1}
- {feedback: watch for the objects you pass, category: missed-object, relationship: '><><', count: 1}
- {feedback: watch for the objects you pass, category: missed-object, relationship: '><>=', count: 1}
- {feedback: watch for the objects you pass, category: missed-object, relationship: '><>>', count: 1}
- {feedback: watch for the objects you pass, category: missed-object, relationship: '>=<<', count: 1}
- {feedback: watch for the objects you pass, category: missed-object, relationship: '>=<=', count: 1}
- {feedback: watch for the objects you pass, category: missed-object, relationship: '>=<>', count: 1}
- {feedback: watch for the objects you pass, category: missed-object, relationship: '>==<', count: 1}
- {feedback: watch for the objects you pass, category: missed-object, relationship: '>===', count: 1}
- {feedback: watch for the objects you pass, category: missed-object, relationship: '>==>', count: 1}
- {feedback: watch for the objects you pass, category: missed-object, relationship: '>=><', count: 1}
- {feedback: watch for the objects you pass, category: missed-object, relationship: '>=>=', count: 1}
- {feedback: watch for the objects you pass, category: missed-object, relationship: '>=>>', count: 1}
- {feedback: watch for the objects you pass, category: missed-object, relationship: '>><<', count: 1}
- {feedback: watch for the objects you pass, category: missed-object, relationship: '>><=', count: 1}
- {feedback: watch for the objects you pass, category: missed-object, relationship: '>><>', count: 1}
- {feedback: watch for the objects you pass, category: missed-object, relationship: '>>=<', count: 1}
- {feedback: watch for the objects you pass, category: missed-object, relationship: '>>==', count: 1}
- {feedback: watch for the objects you pass, category: missed-object, relationship: '>>=>', count: 1}
- {feedback: watch for the objects you pass, category: missed-object, relationship: '>>><', count: 1}
- {feedback: watch for the objects you pass, category: missed-object, relationship: '>>>=', count: 1}
- {feedback: watch for the objects you pass, category: missed-object, relationship: '>>>>', count: 1}
