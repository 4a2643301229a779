# sources of skelsym/io
