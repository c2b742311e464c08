/*!
  \file TomlReader.h
  \brief The subset of TOML a recording's sequence.toml is written in (internal to the recording
  module): comments, tables, bare, quoted and dotted keys, inline tables, one-line strings, integers,
  floats, booleans and arrays. The rest of TOML (multi-line strings, dates, arrays of tables) is
  refused, naming the line.
*/
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace visp_active
{
namespace toml
{
/*! A TOML value. */
struct Value {
  /*! Its TOML type. */
  enum class Kind { Integer, Float, String, Boolean, Array, Table } kind = Kind::Integer;
  long long integer = 0; //!< Kind::Integer
  double number = 0;     //!< Kind::Float (outOfRange: beyond a double's range, then NaN)
  bool outOfRange = false; //!< a float literal beyond a double's range (1e400)
  bool boolean = false;  //!< Kind::Boolean
  std::string text;      //!< Kind::String
  std::vector<Value> items; //!< Kind::Array
  std::vector<std::pair<std::string, Value>> fields; //!< Kind::Table (an inline table)

  /*! As TOML writes it (strings in double quotes, floats with a point), cut to 60 characters. */
  std::string show() const;
};

/*! A key of the document, dotted from its table (camera.px), with its value and its line. */
struct Entry {
  std::string key; //!< the full dotted key
  Value value;     //!< its value (an inline table is also flattened into entries of its own keys)
  unsigned int line = 0; //!< the line it is on (1 first)
};

/*! The entries of the document \p text, in their order; every key defined once. Throws
    std::invalid_argument "line L, column C: what is wrong" for what is not TOML or not of the subset. */
std::vector<Entry> parse(const std::string &text);

/*! \p value as TOML writes a float: the shortest text that reads back as the same double, with
    ".0" where it would read as an integer; inf and nan as TOML writes them. */
std::string floatText(double value);
} // namespace toml
} // namespace visp_active
