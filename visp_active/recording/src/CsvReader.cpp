#include "CsvReader.h"

#include <cctype>
#include <charconv>
#include <clocale>
#include <cstdlib>
#include <stdexcept>

#include <locale.h>

namespace visp_active
{
CsvRows::CsvRows(const std::string &text)
{
  std::size_t i = 0, line = 1;
  const std::size_t n = text.size();
  const auto lineEnd = [&](std::size_t k) { return text[k] == '\n' || text[k] == '\r'; };
  const auto skipLineEnd = [&]() { // at a line end: past it
    i += text[i] == '\r' && i + 1 < n && text[i + 1] == '\n' ? 2 : 1;
    ++line;
  };
  m_start.push_back(0);
  while (i < n) {
    if (lineEnd(i)) { // an empty line: a row of no cell
      skipLineEnd();
      m_start.push_back(m_cells.size());
      continue;
    }
    for (;;) {
      if (i < n && text[i] == '"') {
        const std::size_t opened = line, start = ++i;
        bool doubled = false;
        for (;; ++i) {
          if (i >= n)
            throw std::invalid_argument("not a CSV file: line " + std::to_string(opened) +
                                        ": a quoted cell is not closed");
          if (text[i] == '"' && i + 1 < n && text[i + 1] == '"') {
            doubled = true;
            ++i;
          } else if (text[i] == '"') {
            break;
          } else {
            line += text[i] == '\n';
          }
        }
        std::string_view cell(text.data() + start, i - start);
        ++i; // the closing quote
        if (doubled) {
          std::string plain;
          for (std::size_t k = 0; k < cell.size(); ++k) { // inside the quotes, every '"' is doubled
            plain += cell[k];
            k += cell[k] == '"';
          }
          m_unquoted.push_back(std::move(plain));
          cell = m_unquoted.back();
        }
        m_cells.push_back(cell);
        if (i < n && text[i] != ',' && !lineEnd(i))
          throw std::invalid_argument("not a CSV file: line " + std::to_string(line) + ": text after a closing quote");
      } else {
        const std::size_t start = i;
        while (i < n && text[i] != ',' && !lineEnd(i))
          ++i;
        m_cells.emplace_back(text.data() + start, i - start);
      }
      if (i < n && text[i] == ',') {
        ++i;
        continue;
      }
      if (i < n)
        skipLineEnd();
      break;
    }
    m_start.push_back(m_cells.size());
  }
  while (size() > 0 && width(size() - 1) == 0) // blank lines an editor left at the end
    m_start.pop_back();
}

bool parseNumber(std::string_view cell, double &value)
{
  std::size_t first = 0, last = cell.size();
  while (first < last && std::isspace(static_cast<unsigned char>(cell[first])))
    ++first;
  while (last > first && std::isspace(static_cast<unsigned char>(cell[last - 1])))
    --last;
  const bool plus = first < last && cell[first] == '+'; // from_chars takes no '+'
  if (plus)
    ++first;
  if (first == last || (plus && (cell[first] == '+' || cell[first] == '-')))
    return false;
  const char *begin = cell.data() + first, *end = cell.data() + last;
  const auto res = std::from_chars(begin, end, value, std::chars_format::general);
  if (res.ptr != end)
    return false;
  if (res.ec == std::errc::result_out_of_range) { // as float() reads it: inf, or 0 below the subnormals
    static const locale_t c = newlocale(LC_ALL_MASK, "C", locale_t(0)); // not the caller's decimal comma
    value = strtod_l(std::string(begin, end).c_str(), nullptr, c);
  }
  return res.ec == std::errc() || res.ec == std::errc::result_out_of_range;
}
} // namespace visp_active
