// Fast reading of delimited numeric text (CSV, TSV, ';' or whitespace
// columns) with a header line: the header is split once, then only the
// wanted columns are converted with std::from_chars (no per-field
// allocation), straight into a row-major array.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace balance::clients {

/// Delimiter sniffed from the header line: the most frequent of tab, ',' and
/// ';' (ties in that order), or ' ' (runs of blanks) when none occurs.
char SniffDelimiter(std::string_view header_line);

/// The header of a table and where its data starts.
struct TableHeader {
  char delimiter = ',';
  /// Column names, surrounding blanks and double quotes removed.
  std::vector<std::string> names;
  /// Byte offset of the first data line in the text.
  size_t data_offset = 0;
  /// 1-based line number of the first data line.
  size_t data_line = 0;
};

/// Reads the header on the line after `skip_lines` lines; a line of numbers
/// is not a header but the first data line (columns "column1".."columnN").
/// Throws InputError
/// (naming `source`) when the text ends before it.
TableHeader ReadTableHeader(std::string_view text, size_t skip_lines,
                            const std::string& source);

/// Converts columns `wanted` (0-based, any order) of every data line into
/// out (row-major, rows x wanted.size()); returns the row count. Stops after
/// max_rows rows when max_rows > 0. Blank lines end the data (only blank
/// lines may follow). Throws InputError naming source, line and column for
/// ragged rows and fields that are not numbers or not finite.
size_t ParseTableRows(std::string_view text, const TableHeader& header,
                      const std::vector<int>& wanted, size_t max_rows,
                      const std::string& source, std::vector<double>* out);

}  // namespace balance::clients
