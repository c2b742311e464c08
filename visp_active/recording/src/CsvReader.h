/*!
  \file CsvReader.h
  \brief The CSV files of a recording (internal to the recording module): a header row naming the
  columns, then rows of cells; commas between cells, double quotes around a cell that holds one.
*/
#pragma once

#include <cstddef>
#include <deque>
#include <string>
#include <string_view>
#include <vector>

namespace visp_active
{
/*!
  \class CsvRows
  \brief The rows of a CSV text, each a list of cells, the header first: lines end in \\n, \\r\\n
  or \\r; a cell in double quotes may hold commas, line ends and doubled quotes (""); an empty line
  is a row of no cell, but for those at the end of the text. The cells are views of the text, which
  must outlive the rows (no copy of a cell but of a quoted one holding "").
*/
class CsvRows
{
public:
  /*! Parses \p text; throws std::invalid_argument "not a CSV file: line L: what" for a quote that
      is not closed or text after a closing quote. */
  explicit CsvRows(const std::string &text);
  /*! Refused: the cells are views of \p text, which must outlive the rows (a temporary would not). */
  explicit CsvRows(std::string &&text) = delete;
  /*! The number of rows, the header included. */
  std::size_t size() const { return m_start.size() - 1; }
  /*! The number of cells of row \p r. */
  std::size_t width(std::size_t r) const { return m_start[r + 1] - m_start[r]; }
  /*! Cell \p c of row \p r. */
  std::string_view cell(std::size_t r, std::size_t c) const { return m_cells[m_start[r] + c]; }

private:
  std::vector<std::string_view> m_cells;
  std::vector<std::size_t> m_start;  // row r is m_cells[m_start[r], m_start[r + 1])
  std::deque<std::string> m_unquoted; // the quoted cells that held "": their text without the doubling
};

/*! The number in \p cell, as Python's float() reads one: spaces around it, a sign, digits with a
    point and an exponent, inf, infinity and nan in any case; false for anything else (1_000, 0x10,
    an empty cell). A magnitude beyond a double's range is infinity, one below it zero. */
bool parseNumber(std::string_view cell, double &value);
} // namespace visp_active
