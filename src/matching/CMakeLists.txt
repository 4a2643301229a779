# sources of skelsym/matching
