"""Acceptance-check signal processing (railmj.assess.acceptance) against hand-computed and
closed-form results, a test module per topic module.

Every expected value here is derived in the test (a formula written out, or a count
done by hand), never taken from the module's own output.
"""
