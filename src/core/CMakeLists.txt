# sources of skelsym/core
target_sources(skelsym PRIVATE version.cpp)
