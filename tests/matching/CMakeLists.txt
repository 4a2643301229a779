# tests of skelsym/matching
