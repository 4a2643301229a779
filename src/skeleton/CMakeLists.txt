# sources of skelsym/skeleton
