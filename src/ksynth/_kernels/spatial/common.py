"""Constants of the spatial search kernels: sizes and tolerances (numba reads them as compile-
time globals).
"""

#: Longest candidate word (segments), insertions included.
MAXN = 16
#: Candidates kept from the enumeration.
KEEP = 12
#: Reach tolerance on the scaled pose error.
TOL_REACH = 1e-12
#: Lagrange-row tolerance.
TOL_KKT = 1e-10
#: A control whose H exceeds 1 by more than this along a candidate is inserted there.
TOL_INSERT = 1e-7
#: Segments shorter than this (time) are dropped and the word solved again.
SLIVER = 1e-9
#: An insertion is kept only if it shortens the path by more than this (relative): gains at
#: rounding level would only add slivers.
INSERT_GAIN = 1e-10
#: Candidates (the shortest) that the insertion step lengthens.
INSERT_FROM = 4
#: Samples per segment where the maximum condition is checked.
NSAMP = 24
