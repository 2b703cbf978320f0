"""ksynth's compiled (numba) kernels, internal; each subpackage is loaded on first use."""
