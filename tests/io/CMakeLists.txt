# tests of skelsym/io
