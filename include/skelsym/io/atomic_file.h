#pragma once
/// \file
/// Writing files so that a crash, a full disk or an exception never leaves a half-written
/// output, and refusing to overwrite the input a tool is reading.

#include <functional>
#include <iosfwd>
#include <string>

namespace skelsym {

/// \brief Writes a file through a temporary file in the same folder, renamed over the target.
///
/// The temporary file has a unique name (`.<name>.<pid>.<n>.tmp`, created exclusively), is
/// flushed and synced, its stream state checked, and only then renamed over `path` (rename is
/// atomic within one file system). An existing target keeps its permission bits; a symbolic
/// link is followed, so the file it points to is replaced and the link stays.
///
/// \param path    file to create or replace
/// \param writer  writes the whole content to the stream it is given
/// \param binary  open the stream in binary mode (no newline translation)
/// \throw IoError the folder is not writable, the stream failed, or the rename failed; the
///        temporary file is removed and the target is unchanged. An exception thrown by
///        `writer` also removes the temporary file: skelsym errors pass through unchanged,
///        other std::exceptions become IoError "<path>: ...".
void write_file_atomically(const std::string& path,
                           const std::function<void(std::ostream&)>& writer, bool binary);

/// \brief Refuses an output path that is the input file (same inode, or same path when the
/// output does not exist yet), so that a tool never destroys the data it is reading.
/// \param output  the file about to be written
/// \param input   the file that was read
/// \throw InvalidInput "refusing to overwrite input file <input> (choose another output)"
void ensure_not_same_file(const std::string& output, const std::string& input);

}  // namespace skelsym
