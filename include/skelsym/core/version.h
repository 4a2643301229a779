#pragma once
/// \file
/// The library's version, for tools' --version and for the files they write.

namespace skelsym {

/// "MAJOR.MINOR.PATCH" of the linked library.
const char* version();

}  // namespace skelsym
