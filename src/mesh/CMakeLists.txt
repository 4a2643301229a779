# sources of skelsym/mesh
