#pragma once
/// \file
/// Atomic replacement of small output files (summary.json, run.xmf, checkpoints): the content is
/// written to a temporary file in the same directory, flushed to disk, and renamed over the target.
/// rename(2) within one file system is atomic, so a reader (or a run killed at any moment) sees
/// either the complete old file or the complete new one, never a partial file.

#include <span>
#include <string>
#include <string_view>

namespace screwdem::io {

/// Writes `content` to `path` atomically (temp file "<path>.tmp.<pid>", rename). With `durable`
/// the data is fsync'ed before the rename, so it also survives a machine crash; without it the
/// guarantee covers a killed process only (the page cache outlives it) and costs no disk sync.
/// Throws std::runtime_error naming the path and the system error when any step fails.
void write_file_atomically(const std::string& path, std::string_view content, bool durable = true);
/// The same for content given as consecutive pieces (written in order, never joined in memory).
void write_file_atomically(const std::string& path, std::span<const std::string_view> pieces, bool durable = true);

/// Rewrites `path` in place (truncate, write, fsync): not atomic, but it needs no disk space beyond
/// the blocks the file already held, so a small file that was written earlier with room to spare
/// can still be updated on a full disk (summary.json after a disk-full failure). Throws
/// screwdem::OutputError naming the file and the system error.
void overwrite_file_in_place(const std::string& path, std::string_view content);

/// Reads a whole file into a string; throws screwdem::InputError naming the file when it cannot
/// be opened or read.
std::string read_whole_file(const std::string& path);

}  // namespace screwdem::io
