target_sources(skelsym PRIVATE affinity.cpp matching_score.cpp genetic_search.cpp backbone.cpp backbone_report.cpp)
