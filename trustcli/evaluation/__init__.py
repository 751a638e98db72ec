"""The paper's evaluation (§5): trials, metrics across repetitions, figures."""
