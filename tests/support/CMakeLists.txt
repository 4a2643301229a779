# tests of skelsym/support
