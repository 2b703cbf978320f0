"""Independent test oracles (not part of the library)."""
