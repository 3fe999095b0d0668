#pragma once
/// \file
/// Line-by-line reading of text files that may be gzip-compressed, with the 1-based number of the
/// last line read for error messages. Reading goes through zlib's gzFile, which decompresses a
/// gzip file (magic bytes 1f 8b, one or more members) and reads any other file as it is.

#include <string>

namespace screwdem::io {

/// Reads lines (without the trailing newline / CR) from a plain or gzip text file.
class LineReader {
public:
    /// Opens `path`; throws InputError when it cannot be opened.
    explicit LineReader(const std::string& path);
    ~LineReader();
    LineReader(const LineReader&) = delete;
    LineReader& operator=(const LineReader&) = delete;

    /// Reads the next line into `line`; false at end of file. Throws InputError (file and line)
    /// when a gzip stream turns out to be damaged or truncated, or reading fails.
    bool next(std::string& line);
    /// 1-based number of the last line returned.
    int line_number() const { return line_; }
    /// The file path.
    const std::string& path() const { return path_; }

private:
    /// Throws InputError if zlib reports an error on the stream.
    void check_stream() const;
    std::string path_;
    void* file_ = nullptr;  // gzFile (zlib.h stays out of the header)
    int line_ = 0;
};

}  // namespace screwdem::io
