// Closes cgal_hidden_begin.h.
#pragma GCC visibility pop
