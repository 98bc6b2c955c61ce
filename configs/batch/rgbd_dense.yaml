# The RGB-D system with its dense photometric-geometric term on (off by default since
# issue 20, docs/rgbd.md), for batch comparisons.
rgbd:
  dense:
    enabled: true
