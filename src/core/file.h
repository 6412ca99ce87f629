// File access rules shared by every stage: how outputs are written (atomically, never over
// something that is not a regular file) and how inputs are opened (regular files only, and
// references confined to the folder of the file that names them).
#pragma once
#include <cstddef>
#include <functional>
#include <string>

namespace radatlas {

/// Where a write to `path` lands. An existing symlink is followed to its final target (the link
/// is kept and the file it names is replaced); an existing target that is not a regular file
/// (directory, device, FIFO, socket) is refused with Error(Input), so it is never replaced.
/// Returns the path to replace: `path` itself, or the symlink's target.
std::string outputTarget(const std::string& path);

/// Writes `size` bytes to `path` by the output rules (outputTarget): through a temporary in the
/// target's directory (its name carries the pid, so two processes never share one), checked
/// write and close, then a rename. An existing target keeps its permission bits. On failure
/// the temporary is removed, the old file is untouched, and Error(System) names `path` and the
/// reason. Cost: one write of `size` bytes.
void writeFileAtomic(const std::string& path, const void* data, size_t size);

/// writeFileAtomic for output made in pieces, so that it never has to be in memory at once:
/// `produce` passes each piece to the sink it is given, which writes it at once; a write error
/// throws from the sink the Error(System) writeFileAtomic reports, so that `produce` stops there.
/// An exception from `produce` removes the temporary and passes through; the old file is untouched.
using FileSink = std::function<void(const void* data, size_t size)>;
void writeFileAtomicStreamed(const std::string& path, const std::function<void(const FileSink& write)>& produce);

/// The same rules for writers that insist on opening a file by name (OpenEXR): `write` fills
/// the temporary whose path it is given and throws on failure. Error(Input) from `write`
/// passes through; any other exception becomes Error(System) naming `path`.
void writeFileAtomicWith(const std::string& path, const std::function<void(const std::string& tmp)>& write);

/// Reads a whole regular file. A directory, FIFO, device or socket is refused with Error(Input)
/// naming `path` (checked before opening, and the file is opened non-blocking and checked again,
/// so a FIFO never blocks); a missing file is Error(Input) "no such file"; a read failure is
/// Error(System).
std::string readRegularFile(const std::string& path);

/// True when `path` is an existing regular file (after following symlinks).
bool isRegularFile(const std::string& path);

/// Resolves `ref`, a relative reference found in file `referrer` (already percent-decoded when
/// it came from a URI), against the folder of `referrer`. Unless `allowOutside`, refuses with
/// Error(Input) "<referrer>: <what> '<ref>' ...": an absolute path, an empty one, a NUL byte,
/// and any path that leaves the folder, after `..` resolution and with symlinks followed.
/// Returns the path to open (folder + ref). Cost: a few stat calls.
std::string resolveInside(const std::string& referrer, const std::string& ref, const std::string& what,
                          bool allowOutside);

/// Temporaries a signal must not leave behind. A writer registers a temporary file or directory
/// while it exists (writeFileAtomic does so for its own), and removeTemporariesNow() removes
/// whatever is registered: a directory with the files directly in it. At most 64 at once (more
/// are simply not registered). removeTemporariesNow is async-signal-safe (no allocation, only
/// unlink/unlinkat/rmdir/getdents), for the CLI's SIGINT/SIGTERM handler.
class TemporaryGuard {
 public:
  TemporaryGuard(const std::string& path, bool directory);
  ~TemporaryGuard();
  TemporaryGuard(const TemporaryGuard&) = delete;
  TemporaryGuard& operator=(const TemporaryGuard&) = delete;

 private:
  int slot_;
};
void removeTemporariesNow();

/// Decodes %XX escapes (URI references); other characters are kept as they are.
std::string percentDecode(const std::string& s);

/// A relative path as a URI reference: every byte but the unreserved ones (A-Z a-z 0-9 - . _ ~) and
/// '/' becomes %XX, so that '%', '#', '?', '+' and spaces in file names read back as written.
std::string percentEncode(const std::string& path);

}  // namespace radatlas
