#include "clients/io/delimited_table.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>

#include "clients/io/input_error.h"

namespace balance::clients {
namespace {

bool IsBlank(char c) { return c == ' ' || c == '\t' || c == '\r'; }

std::string CleanName(std::string_view field) {
  while (!field.empty() && (IsBlank(field.front()) || field.front() == '"')) field.remove_prefix(1);
  while (!field.empty() && (IsBlank(field.back()) || field.back() == '"')) field.remove_suffix(1);
  return std::string(field);
}

std::string_view LineAt(std::string_view text, size_t offset, size_t* next) {
  const size_t end = text.find('\n', offset);
  *next = end == std::string_view::npos ? text.size() : end + 1;
  std::string_view line = text.substr(offset, (end == std::string_view::npos ? text.size() : end) - offset);
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  return line;
}

std::vector<std::string> SplitHeader(std::string_view line, char delimiter) {
  std::vector<std::string> names;
  if (delimiter == ' ') {
    size_t i = 0;
    while (i < line.size()) {
      while (i < line.size() && IsBlank(line[i])) ++i;
      if (i == line.size()) break;
      size_t j = i;
      while (j < line.size() && !IsBlank(line[j])) ++j;
      names.push_back(CleanName(line.substr(i, j - i)));
      i = j;
    }
    return names;
  }
  size_t start = 0;
  for (;;) {
    const size_t end = line.find(delimiter, start);
    names.push_back(CleanName(line.substr(start, end == std::string_view::npos ? end : end - start)));
    if (end == std::string_view::npos) break;
    start = end + 1;
  }
  return names;
}

}  // namespace

char SniffDelimiter(std::string_view header_line) {
  size_t best_count = 0;
  char best = ' ';
  for (const char candidate : {'\t', ',', ';'}) {
    size_t count = 0;
    for (const char c : header_line) count += c == candidate;
    if (count > best_count) {
      best_count = count;
      best = candidate;
    }
  }
  return best;
}

TableHeader ReadTableHeader(std::string_view text, size_t skip_lines,
                            const std::string& source) {
  size_t offset = 0, next = 0;
  for (size_t i = 0; i < skip_lines; ++i) {
    if (offset >= text.size()) FailAt(source, 0, "", "the file ends before the header line");
    LineAt(text, offset, &next);
    offset = next;
  }
  if (offset >= text.size()) FailAt(source, 0, "", "the file has no header line");
  const std::string_view line = LineAt(text, offset, &next);
  TableHeader header;
  header.delimiter = SniffDelimiter(line);
  header.names = SplitHeader(line, header.delimiter);
  header.data_offset = next;
  header.data_line = skip_lines + 2;
  // A first line of numbers is data: the columns are named column1..N.
  const bool numeric = std::all_of(header.names.begin(), header.names.end(), [](const std::string& name) {
    double value = 0.0;
    const auto [stop, ec] = std::from_chars(name.data(), name.data() + name.size(), value);
    return !name.empty() && ec == std::errc() && stop == name.data() + name.size();
  });
  if (numeric) {
    for (size_t i = 0; i < header.names.size(); ++i) header.names[i] = "column" + std::to_string(i + 1);
    header.data_offset = offset;
    header.data_line = skip_lines + 1;
  }
  for (size_t i = 0; i < header.names.size(); ++i) {
    if (header.names[i].empty()) {
      FailAt(source, skip_lines + 1, "", "header column " + std::to_string(i + 1) + " has no name");
    }
  }
  return header;
}

size_t ParseTableRows(std::string_view text, const TableHeader& header,
                      const std::vector<int>& wanted, size_t max_rows,
                      const std::string& source, std::vector<double>* out) {
  const size_t width = header.names.size();
  const size_t stride = wanted.size();
  // slot[c] = position of column c in a row of `out`, or -1 to skip it.
  std::vector<int> slot(width, -1);
  for (size_t k = 0; k < wanted.size(); ++k) slot[wanted[k]] = static_cast<int>(k);
  const char delimiter = header.delimiter;
  const bool blanks = delimiter == ' ';
  const char* p = text.data() + header.data_offset;
  const char* const end = text.data() + text.size();
  // Reserve from the first line's length so large files grow once.
  if (p < end) {
    const void* nl = std::memchr(p, '\n', end - p);
    const size_t line_bytes = nl ? static_cast<const char*>(nl) - p + 1 : end - p;
    out->reserve(out->size() + (static_cast<size_t>(end - p) / std::max<size_t>(line_bytes, 1) + 2) * stride);
  }
  size_t rows = 0;
  size_t line = header.data_line;
  const size_t base = out->size();
  auto fail_column = [&](size_t column, const char* reason) {
    FailAt(source, line, header.names[column], reason);
  };
  while (p < end && (max_rows == 0 || rows < max_rows)) {
    if (*p == '\n' || *p == '\r') {
      // A blank line: the data ends; anything after it but blanks is an error.
      for (const char* q = p; q < end; ++q) {
        if (!IsBlank(*q) && *q != '\n') FailAt(source, line, "", "blank line inside the data");
      }
      break;
    }
    out->resize(base + (rows + 1) * stride);
    double* row = out->data() + base + rows * stride;
    for (size_t c = 0; c < width; ++c) {
      if (blanks) {
        while (p < end && (*p == ' ' || *p == '\t')) ++p;
      }
      if (p >= end || *p == '\n' || (*p == '\r' && (p + 1 >= end || p[1] == '\n'))) {
        FailAt(source, line, "", "has " + std::to_string(c) + " columns, the header has " +
                                     std::to_string(width));
      }
      if (slot[c] >= 0) {
        const char* q = p;
        while (q < end && *q == ' ') ++q;
        if (q < end && *q == '+') ++q;
        double value = 0.0;
        const auto [stop, ec] = std::from_chars(q, end, value);
        if (ec != std::errc() && ec != std::errc::result_out_of_range) {
          fail_column(c, "is not a number");
        }
        if (!std::isfinite(value) || ec == std::errc::result_out_of_range) {
          fail_column(c, "is not a finite number");
        }
        p = stop;
        if (!blanks) {
          while (p < end && *p == ' ') ++p;
        }
        row[slot[c]] = value;
      } else if (blanks) {
        while (p < end && *p != ' ' && *p != '\t' && *p != '\n' && *p != '\r') ++p;
      } else {
        while (p < end && *p != delimiter && *p != '\n') ++p;
        if (p > text.data() && p[-1] == '\r' && (p >= end || *p == '\n')) --p;
      }
      // Now at a delimiter, the line end or junk after a number.
      const bool last = c + 1 == width;
      if (blanks) {
        if (p < end && *p == '\r') ++p;
        if (p < end && *p != ' ' && *p != '\t' && *p != '\n') fail_column(c, "is not a number");
        if (last) {
          while (p < end && (*p == ' ' || *p == '\t' || *p == '\r')) ++p;
          if (p < end && *p != '\n') {
            FailAt(source, line, "", "has more columns than the header (" + std::to_string(width) + ")");
          }
        }
      } else if (!last) {
        if (p >= end || *p != delimiter) {
          if (p >= end || *p == '\n' || *p == '\r') {
            FailAt(source, line, "", "has " + std::to_string(c + 1) +
                                         " columns, the header has " + std::to_string(width));
          }
          fail_column(c, "is not a number");
        }
        ++p;
      } else {
        if (p < end && *p == '\r') ++p;
        if (p < end && *p != '\n') {
          if (*p == delimiter) {
            FailAt(source, line, "", "has more columns than the header (" + std::to_string(width) + ")");
          }
          fail_column(c, "is not a number");
        }
      }
    }
    if (p < end) ++p;  // the '\n'
    ++rows;
    ++line;
  }
  return rows;
}

}  // namespace balance::clients
