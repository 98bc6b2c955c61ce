# Place recognition (issue 18): the binary bag-of-words vocabulary tree (k-means++ over
# ORB descriptors, tf-idf, L1 score), its file, and the keyframe database with an
# inverse index (docs/loop.md). DBoW2 is not in Debian; this is inspectmap's own.
inspectmap_module(place
  SOURCES vocabulary.cc
  PUBLIC_DEPS inspectmap::util)
