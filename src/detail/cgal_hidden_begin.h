// Included right before a translation unit's CGAL headers (paired with cgal_hidden_end.h).
//
// CGAL's templates are then instantiated with hidden visibility, so that a program that also
// instantiates them (with other allocators or options) cannot interpose its copies on the
// library's: the benchmark, which calls CGAL's MCF directly, crashed on exactly that ODR clash.
// GMP and MPFR are declared first: their functions live in other shared libraries and must
// stay visible. No include guard: the pragma must apply at every inclusion.
#include <gmp.h>
#include <mpfr.h>
#pragma GCC visibility push(hidden)
