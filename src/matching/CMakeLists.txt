# sources of skelsym/matching
target_sources(skelsym PRIVATE
  graph_matching.cpp hungarian.cpp compact_problem.cpp exact_matcher.cpp spectral_ipfp.cpp
  fgm.cpp)
