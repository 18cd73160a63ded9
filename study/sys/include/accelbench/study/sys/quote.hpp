#pragma once
// Quoting for a POSIX shell, for every command line the bench writes or runs through /bin/sh
// (Slurm scripts, external estimator commands).
#include <string>
#include <string_view>

namespace accelbench::study {

/// text as one shell word: wrapped in single quotes, each ' written as '\'' (close, escaped
/// quote, reopen). Inside single quotes every byte is literal ($, `, \, ", newline, globs), so
/// the shell reads the result back as exactly text, the empty string included. text must not
/// hold a NUL byte (no shell word or argv entry can).
std::string shell_quote(std::string_view text);

}  // namespace accelbench::study
