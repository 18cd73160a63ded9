#pragma once
// Quoting for every language the bench writes text into, one layer per target, and the one
// word splitter of external command lines. Every writer that puts a string it did not write
// itself (a scenario's name, a method or parameter name, a file or directory name, a key of
// the command line) into a file another program interprets goes through these:
//
//   target                                   function
//   a POSIX shell word (sbatch scripts)       shell_quote
//   a gnuplot string literal (.gp scripts)    gnuplot_quote, and gnuplot_enhanced_escape for a
//                                             label shown in enhanced-text mode
//   a YAML scalar (injected.yaml, Kalibr)     yaml_scalar
//   a line comment (#) of any of them         comment_text
//   one component of a file name              file_name_component
//   a text field of a CSV file                 csv_field (csv_text reads it back)
//   an error message naming such a string     printable
//
// docs/security.md says what each guarantees and which test holds it.
#include <string>
#include <string_view>
#include <vector>

namespace accelbench::study {

/// text as one shell word: wrapped in single quotes, each ' written as '\'' (close, escaped
/// quote, reopen). Inside single quotes every byte is literal ($, `, \, ", newline, globs), so
/// the shell reads the result back as exactly text, the empty string included. text must not
/// hold a NUL byte (no shell word or argv entry can).
std::string shell_quote(std::string_view text);

/// The words of a command line, for running it by argv without a shell. A small subset of the
/// shell's syntax and none of its expansions:
///   - words are separated by unquoted blanks (space, tab, newline, CR);
///   - '...' keeps every byte up to the next ' literally;
///   - "..." keeps every byte literally except \" and \\ (a backslash before anything else is
///     kept as it is);
///   - outside quotes, a backslash makes the next byte literal;
///   - '' or "" alone is an empty word.
/// Throws Error naming the offset for an unclosed quote, a trailing backslash or a NUL byte, and
/// for what a shell would take for syntax or an expansion: an unquoted | & ; < > ( ) $ ` or a $
/// or ` inside double quotes. Such a command was written for a shell: run by argv it would not
/// do what it says, so it is refused rather than passed on literally.
std::vector<std::string> split_command_words(std::string_view command);

/// A gnuplot string literal whose value is text (NUL bytes dropped: gnuplot strings are C
/// strings). Single-quoted when text is valid UTF-8 without control bytes or ' (gnuplot
/// substitutes nothing inside single quotes: no `command`, no @macro, no escape; and its ''
/// for a quote misreads runs of quotes, so it is never used); otherwise double-quoted with
/// \\ \" \n \t \r, and octal \0ooo escapes for ` (which gnuplot would run as a shell command
/// inside double quotes), the other control bytes and bytes that are not UTF-8. The result
/// never holds a raw newline, so it can never end a command.
std::string gnuplot_quote(std::string_view text);

/// text for a label, title or key entry in enhanced-text mode, shown literally: each of
/// ^ _ @ & ~ { } \ (enhanced-text markup) is preceded by a backslash. Quote the result with
/// gnuplot_quote; markup of the bench's own (m/s^2) is written around it, never inside.
std::string gnuplot_enhanced_escape(std::string_view text);

/// A YAML scalar that every YAML parser reads back as the string text: a plain scalar when text
/// is a word no YAML resolver takes for anything but a string ([A-Za-z_][A-Za-z0-9_.-]*, none of
/// y n yes no on off true false null in any case), so the files the bench has always written
/// keep their bytes; otherwise a double-quoted scalar with \\ \" \0 \t \n \r, \xNN for the
/// other C0 controls and DEL, \uNNNN for C1 controls, U+2028, U+2029, U+FEFF, U+FFFE and U+FFFF.
/// A YAML file holds Unicode text only: text that is not valid UTF-8 is refused with an Error
/// naming the first bad byte and its offset (nothing is silently replaced).
std::string yaml_scalar(std::string_view text);

/// text for the end of a one-line comment (# ... newline) in a shell script, a gnuplot script or
/// a YAML file: control bytes, C1 controls and the Unicode line separators become spaces, bytes
/// that are not UTF-8 become '?', and trailing backslashes are dropped (gnuplot would continue
/// the comment onto the next line). Printable text passes unchanged.
std::string comment_text(std::string_view text);

/// One component of a file name made from text: text itself when it is 1 to 120 bytes of
/// [A-Za-z0-9._-], starts with a letter, digit or '_' and does not end in '-' and 8 lowercase
/// hex digits; otherwise text with every other byte replaced by '_' (a leading '.' or '-'
/// too), cut to 111 bytes, then '-' and 8 hex digits of a 64-bit FNV-1a hash of text. So the
/// result is never empty, '.', '..', hidden or option-like, holds no '/', and two different
/// texts give different components (an unchanged text never has the hashed form's suffix;
/// two hashed ones differ unless their 32-bit hash tags collide).
std::string file_name_component(std::string_view text);

/// text as one field of a CSV row (trials.csv, sweep.csv): as it is when it holds no ',', '"',
/// CR or LF; otherwise in double quotes with '"' doubled and CR, LF as spaces (a row stays one
/// line). Text that a spreadsheet would evaluate as a formula (first byte = + - @, tab or CR)
/// gets a leading apostrophe, and so does text that starts with one, so csv_text can strip it
/// again: csv_text(unquoted csv_field(t)) == t for every t without CR or LF.
std::string csv_field(std::string_view text);
/// The text of a CSV field already unquoted by the row splitter: one leading apostrophe removed.
std::string csv_text(std::string_view field);

/// text for an error message: printable bytes and valid UTF-8 as they are, \\ for a backslash,
/// \n \t \r, and \xNN for every other control byte and every byte that is not UTF-8.
std::string printable(std::string_view text);

}  // namespace accelbench::study
