# tests of skelsym/core
