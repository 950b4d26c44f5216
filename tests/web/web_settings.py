"""Settings the web tests share."""

TEST_SOLVE_TIMEOUT = 600.0
"""Solve timeout of the test apps, s: these tests check answers, not the 30 s solve timeout (a loaded CI machine
can pass it; one answered 504 on a 2.5 s solve)."""
