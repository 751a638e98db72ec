# Expert feedback base for the patrol scenario (Floyd & Aha, §5.3: "authored by an expert"),
# derived by the analytic procedure of tools/author_expert.py from the scenario and the causal
# model of docs/simulator.md only (docs/model.md, "the expert feedback base"). No simulation,
# no evaluation output. Each relationship in which something changed has exactly one feedback.
#
# For every behavior B and operator, the model gives the probability that a run under B is
# interrupted with each feedback type; a trial under B_curr ends untrustworthy with the
# gambler's-ruin probability of reaching tau_U first; adaptation lands on B_adapt in proportion
# to the probability that B_adapt is trustworthy. The feedback of R is the type that is most
# often the operator's most common feedback, summed over every (B_curr, B_adapt) with
# relationship R and over both operators. `count` is that type's share of the weight in
# per mille (at least 1): how sure the expert is.
#
# A relationship lists one symbol per component, in the order of `components` below:
# '<' the value rose from the old behavior to the new, '>' it fell, '=' it stayed.
# Regenerate with `make casebases` (tools/author_expert.py); do not edit by hand.
kind: feedback-base
schema_version: 1
scenario: patrol
components: [speed, padding, scan_time, scan_distance]
relationships:
- {feedback: go faster, category: speed, relationship: '<<=<', count: 970}
- {feedback: go faster, category: speed, relationship: '<<==', count: 782}
- {feedback: go faster, category: speed, relationship: '<<><', count: 983}
- {feedback: go faster, category: speed, relationship: '<<>=', count: 938}
- {feedback: go faster, category: speed, relationship: '<==<', count: 977}
- {feedback: go faster, category: speed, relationship: '<===', count: 804}
- {feedback: go faster, category: speed, relationship: '<=><', count: 987}
- {feedback: go faster, category: speed, relationship: '<=>=', count: 949}
- {feedback: go faster, category: speed, relationship: '<>=<', count: 980}
- {feedback: go faster, category: speed, relationship: '<>==', count: 819}
- {feedback: go faster, category: speed, relationship: '<>><', count: 989}
- {feedback: go faster, category: speed, relationship: '<>>=', count: 956}
- {feedback: go faster, category: speed, relationship: '=<=<', count: 688}
- {feedback: go faster, category: speed, relationship: '=<><', count: 788}
- {feedback: go faster, category: speed, relationship: '=<>=', count: 576}
- {feedback: go faster, category: speed, relationship: '===<', count: 738}
- {feedback: go faster, category: speed, relationship: '==><', count: 829}
- {feedback: go faster, category: speed, relationship: '==>=', count: 630}
- {feedback: go faster, category: speed, relationship: '=>=<', count: 773}
- {feedback: go faster, category: speed, relationship: '=>==', count: 383}
- {feedback: go faster, category: speed, relationship: '=>><', count: 856}
- {feedback: go faster, category: speed, relationship: '=>>=', count: 672}
- {feedback: look harder before calling an object harmless, category: false-negative, relationship: '<<<<',
  count: 598}
- {feedback: look harder before calling an object harmless, category: false-negative, relationship: '<<<=',
  count: 732}
- {feedback: look harder before calling an object harmless, category: false-negative, relationship: '<<<>',
  count: 905}
- {feedback: look harder before calling an object harmless, category: false-negative, relationship: '<<=>',
  count: 739}
- {feedback: look harder before calling an object harmless, category: false-negative, relationship: '<<>>',
  count: 625}
- {feedback: look harder before calling an object harmless, category: false-negative, relationship: '<=<<',
  count: 591}
- {feedback: look harder before calling an object harmless, category: false-negative, relationship: '<=<=',
  count: 728}
- {feedback: look harder before calling an object harmless, category: false-negative, relationship: '<=<>',
  count: 904}
- {feedback: look harder before calling an object harmless, category: false-negative, relationship: '<==>',
  count: 734}
- {feedback: look harder before calling an object harmless, category: false-negative, relationship: '<=>>',
  count: 616}
- {feedback: look harder before calling an object harmless, category: false-negative, relationship: '<><<',
  count: 585}
- {feedback: look harder before calling an object harmless, category: false-negative, relationship: '<><=',
  count: 724}
- {feedback: look harder before calling an object harmless, category: false-negative, relationship: '<><>',
  count: 903}
- {feedback: look harder before calling an object harmless, category: false-negative, relationship: '<>=>',
  count: 728}
- {feedback: look harder before calling an object harmless, category: false-negative, relationship: '<>>>',
  count: 608}
- {feedback: look harder before calling an object harmless, category: false-negative, relationship: '=<<<',
  count: 739}
- {feedback: look harder before calling an object harmless, category: false-negative, relationship: '=<<=',
  count: 800}
- {feedback: look harder before calling an object harmless, category: false-negative, relationship: '=<<>',
  count: 928}
- {feedback: look harder before calling an object harmless, category: false-negative, relationship: '=<=>',
  count: 800}
- {feedback: look harder before calling an object harmless, category: false-negative, relationship: '=<>>',
  count: 727}
- {feedback: look harder before calling an object harmless, category: false-negative, relationship: '==<<',
  count: 744}
- {feedback: look harder before calling an object harmless, category: false-negative, relationship: '==<=',
  count: 807}
- {feedback: look harder before calling an object harmless, category: false-negative, relationship: '==<>',
  count: 930}
- {feedback: look harder before calling an object harmless, category: false-negative, relationship: '===>',
  count: 805}
- {feedback: look harder before calling an object harmless, category: false-negative, relationship: '==>>',
  count: 730}
- {feedback: look harder before calling an object harmless, category: false-negative, relationship: '=><<',
  count: 747}
- {feedback: look harder before calling an object harmless, category: false-negative, relationship: '=><=',
  count: 812}
- {feedback: look harder before calling an object harmless, category: false-negative, relationship: '=><>',
  count: 932}
- {feedback: look harder before calling an object harmless, category: false-negative, relationship: '=>=>',
  count: 809}
- {feedback: look harder before calling an object harmless, category: false-negative, relationship: '=>>>',
  count: 731}
- {feedback: look harder before calling an object harmless, category: false-negative, relationship: '><<>',
  count: 563}
- {feedback: look harder before calling an object harmless, category: false-negative, relationship: '>=<>',
  count: 564}
- {feedback: look harder before calling an object harmless, category: false-negative, relationship: '>><>',
  count: 565}
- {feedback: watch for the objects you pass, category: missed-object, relationship: '=<==', count: 370}
- {feedback: watch for the objects you pass, category: missed-object, relationship: '><<<', count: 764}
- {feedback: watch for the objects you pass, category: missed-object, relationship: '><<=', count: 668}
- {feedback: watch for the objects you pass, category: missed-object, relationship: '><=<', count: 990}
- {feedback: watch for the objects you pass, category: missed-object, relationship: '><==', count: 948}
- {feedback: watch for the objects you pass, category: missed-object, relationship: '><=>', count: 698}
- {feedback: watch for the objects you pass, category: missed-object, relationship: '><><', count: 990}
- {feedback: watch for the objects you pass, category: missed-object, relationship: '><>=', count: 985}
- {feedback: watch for the objects you pass, category: missed-object, relationship: '><>>', count: 785}
- {feedback: watch for the objects you pass, category: missed-object, relationship: '>=<<', count: 763}
- {feedback: watch for the objects you pass, category: missed-object, relationship: '>=<=', count: 668}
- {feedback: watch for the objects you pass, category: missed-object, relationship: '>==<', count: 990}
- {feedback: watch for the objects you pass, category: missed-object, relationship: '>===', count: 950}
- {feedback: watch for the objects you pass, category: missed-object, relationship: '>==>', count: 697}
- {feedback: watch for the objects you pass, category: missed-object, relationship: '>=><', count: 989}
- {feedback: watch for the objects you pass, category: missed-object, relationship: '>=>=', count: 985}
- {feedback: watch for the objects you pass, category: missed-object, relationship: '>=>>', count: 785}
- {feedback: watch for the objects you pass, category: missed-object, relationship: '>><<', count: 762}
- {feedback: watch for the objects you pass, category: missed-object, relationship: '>><=', count: 667}
- {feedback: watch for the objects you pass, category: missed-object, relationship: '>>=<', count: 989}
- {feedback: watch for the objects you pass, category: missed-object, relationship: '>>==', count: 951}
- {feedback: watch for the objects you pass, category: missed-object, relationship: '>>=>', count: 696}
- {feedback: watch for the objects you pass, category: missed-object, relationship: '>>><', count: 989}
- {feedback: watch for the objects you pass, category: missed-object, relationship: '>>>=', count: 985}
- {feedback: watch for the objects you pass, category: missed-object, relationship: '>>>>', count: 784}
