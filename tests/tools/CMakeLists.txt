# tests of skelsym/tools
