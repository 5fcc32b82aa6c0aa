"""The code as it stood before the performance work of issue 17, kept verbatim (imports made
absolute) so the tests can check that the faster code computes the same results: the
transforms, the compiled rig, the OBJ reader, and the profiles and grid."""
