# tests of skelsym/skeleton
