#pragma once
/// \file
/// The library's error hierarchy. Every error a user can cause is one of these, with a message
/// that names the input and says what to do ("mesh.obj: 3 connected components; ...").

#include <stdexcept>
#include <string>

namespace skelsym {

/// Base of every skelsym error; tools catch this one and exit with a one-line reason.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The input is well-formed as a file but unusable for the algorithm (empty mesh, NaN
/// coordinates, open mesh where a closed one is needed, too few end nodes, ...).
class InvalidInput : public Error {
 public:
  using Error::Error;
};

/// A file could not be read or written, or its content does not follow its format.
class IoError : public Error {
 public:
  using Error::Error;
};

/// A numerical solver failed in a way the caller cannot recover from by changing options.
class SolverError : public Error {
 public:
  using Error::Error;
};

}  // namespace skelsym
