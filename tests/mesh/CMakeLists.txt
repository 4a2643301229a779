# tests of skelsym/mesh
