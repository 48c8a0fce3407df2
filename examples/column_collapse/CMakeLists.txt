# The 2D granular column collapse (docs/examples/column_collapse.md): a settled column of
# polydisperse discs released by removing a gate, run-out against the published scaling laws.
# Runs of several minutes; scripts/column_collapse.py runs the aspect ratios. Not a test.
bpcm_example(column_collapse)
