# A design-space sweep on the parameter set of thesis §4.4: for which error bound gamma and speed
# bound kb do the Nagumo (boundary) forms of Prop. 1, Prop. 2 (and Cor. 1) hold, and where is the filter's QP
# infeasible? 3 x 2 = 6 cells, a few seconds. Run: relsafe sweep examples/sweeps/thesis-gamma-kb.yaml --out out/sweep
# (docs/sweep.md).
name: thesis-4.4 gamma x kb
base: ../params/thesis-4.4.yaml
axes:
  - {key: safety.gamma, values: [0.1, 0.3, 0.6]}   # a pair key: both robots take the value
  - {key: safety.kb, linspace: [0.7072, 1.0, 2]}
compute:
  claims: [prop1.boundary, prop2.boundary, cor1.boundary]   # Cor. 1 ignores the error: falsified
  feasibility: true
  max_boxes: 20000      # prover boxes per pass of a claim, per cell (the certificate's --max-boxes)
  search_budget: 500    # witness-search evaluations per claim, per cell
  seed: 1
