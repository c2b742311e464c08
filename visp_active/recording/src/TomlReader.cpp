#include "TomlReader.h"
#include "RecordingFile.h"

#include <visp_active/internal/Checks.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <set>
#include <stdexcept>

namespace visp_active
{
namespace toml
{
namespace
{
constexpr int kMaxDepth = 32; // arrays and inline tables nested deeper are refused, not recursed into

bool isBareKeyChar(char c)
{
  return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' || c == '-';
}

bool isDigit(char c) { return c >= '0' && c <= '9'; }

// The digits of \p token from \p i (in \p base) with single underscores between them, into out;
// the index after them, or npos when an underscore is not between two digits.
std::size_t digits(const std::string &token, std::size_t i, int base, std::string &out)
{
  const auto isBaseDigit = [base](char c) {
    if (base == 16)
      return isDigit(c) || (c >= 'a' && c <= 'f') || (c >= 'A' && c <= 'F');
    return c >= '0' && c < '0' + base;
  };
  const std::size_t start = i;
  for (; i < token.size(); ++i) {
    if (isBaseDigit(token[i]))
      out += token[i];
    else if (token[i] == '_' && i > start && isBaseDigit(token[i - 1]) && i + 1 < token.size() &&
             isBaseDigit(token[i + 1]))
      continue;
    else if (token[i] == '_')
      return std::string::npos;
    else
      break;
  }
  return i;
}

void appendUtf8(std::string &out, unsigned long cp)
{
  if (cp < 0x80) {
    out += static_cast<char>(cp);
  } else if (cp < 0x800) {
    out += static_cast<char>(0xc0 | (cp >> 6));
    out += static_cast<char>(0x80 | (cp & 0x3f));
  } else if (cp < 0x10000) {
    out += static_cast<char>(0xe0 | (cp >> 12));
    out += static_cast<char>(0x80 | ((cp >> 6) & 0x3f));
    out += static_cast<char>(0x80 | (cp & 0x3f));
  } else {
    out += static_cast<char>(0xf0 | (cp >> 18));
    out += static_cast<char>(0x80 | ((cp >> 12) & 0x3f));
    out += static_cast<char>(0x80 | ((cp >> 6) & 0x3f));
    out += static_cast<char>(0x80 | (cp & 0x3f));
  }
}

std::string join(const std::vector<std::string> &parts)
{
  std::string out;
  for (const std::string &p : parts)
    out += (out.empty() ? "" : ".") + p;
  return out;
}

class Parser
{
public:
  explicit Parser(const std::string &text) : m_s(text) {}

  std::vector<Entry> document()
  {
    for (;;) {
      spaces();
      comment();
      if (end())
        return std::move(m_entries);
      if (newline())
        continue;
      if (peek() == '[') {
        tableHeader();
      } else {
        const unsigned int line = m_line;
        const std::size_t column = m_i - m_lineStart + 1;
        const std::string key = keyAndEquals();
        define(m_table.empty() ? key : m_table + "." + key, value(0), line, column);
      }
      endOfLine();
    }
  }

private:
  [[noreturn]] void fail(const std::string &what) const { failAt(m_line, m_i - m_lineStart + 1, what); }
  [[noreturn]] static void failAt(unsigned int line, std::size_t column, const std::string &what)
  {
    throw std::invalid_argument("line " + std::to_string(line) + ", column " + std::to_string(column) + ": " + what);
  }
  bool end() const { return m_i >= m_s.size(); }
  char peek(std::size_t ahead = 0) const { return m_i + ahead < m_s.size() ? m_s[m_i + ahead] : '\0'; }
  void spaces()
  {
    while (peek() == ' ' || peek() == '\t')
      ++m_i;
  }
  void comment()
  {
    if (peek() != '#')
      return;
    for (; !end() && peek() != '\n' && !(peek() == '\r' && peek(1) == '\n'); ++m_i)
      if (isControl(peek()))
        fail("a control character in a comment");
  }
  static bool isControl(char c) { return (static_cast<unsigned char>(c) < 0x20 && c != '\t') || c == 0x7f; }
  bool newline()
  {
    if (peek() == '\r' && peek(1) == '\n')
      ++m_i;
    else if (peek() != '\n')
      return false;
    ++m_i;
    ++m_line;
    m_lineStart = m_i;
    return true;
  }
  void endOfLine()
  {
    spaces();
    comment();
    if (!end() && !newline())
      fail("expected the end of the line, got '" + characterAt(m_s, m_i) + "'");
  }
  // whitespace, comments and newlines: what may stand between the values of an array
  void blank()
  {
    do {
      spaces();
      comment();
    } while (newline());
  }

  void tableHeader()
  {
    if (peek(1) == '[')
      fail("arrays of tables ([[...]]) are not part of a recording's header");
    ++m_i;
    spaces();
    const std::vector<std::string> parts = keyParts();
    spaces();
    if (peek() != ']')
      fail("expected ']' at the end of the table header");
    ++m_i;
    const std::string name = join(parts);
    if (m_values.count(name) || !m_tables.insert(name).second)
      fail("table [" + name + "] defined twice");
    m_table = name;
  }

  std::vector<std::string> keyParts()
  {
    std::vector<std::string> parts;
    for (;;) {
      if (peek() == '"')
        parts.push_back(basicString());
      else if (peek() == '\'')
        parts.push_back(literalString());
      else {
        const std::size_t start = m_i;
        while (isBareKeyChar(peek()))
          ++m_i;
        if (m_i == start)
          fail(end() || peek() == '\n' ? "expected a key" : "expected a key, got '" + characterAt(m_s, m_i) + "'");
        parts.push_back(m_s.substr(start, m_i - start));
      }
      spaces();
      if (peek() != '.')
        return parts;
      ++m_i;
      spaces();
    }
  }

  // `key =`: the (dotted) key, the parser left at its value
  std::string keyAndEquals()
  {
    const std::string key = join(keyParts());
    spaces();
    if (peek() != '=')
      fail("expected '=' after the key '" + key + "'");
    ++m_i;
    spaces();
    return key;
  }

  // Defines key (and, for an inline table, its keys), named at the line and column of its key; a
  // key twice, or a key below a value, is refused.
  void define(const std::string &key, Value v, unsigned int line, std::size_t column)
  {
    if (m_values.count(key) || m_tables.count(key) || m_prefixes.count(key))
      failAt(line, column, "key '" + key + "' defined twice");
    for (std::size_t dot = key.find('.'); dot != std::string::npos; dot = key.find('.', dot + 1)) {
      const std::string prefix = key.substr(0, dot);
      if (m_values.count(prefix))
        failAt(line, column, "key '" + key + "': '" + prefix + "' is a value, not a table");
      m_prefixes.insert(prefix);
    }
    if (v.kind == Value::Kind::Table) { // a table, closed: [key] later defines it twice
      m_tables.insert(key);
      for (const auto &field : v.fields)
        define(key + "." + field.first, field.second, line, column);
    } else {
      m_values.insert(key);
    }
    m_entries.push_back({key, std::move(v), line});
  }

  Value value(int depth)
  {
    if (depth > kMaxDepth)
      fail("nested too deeply (more than " + std::to_string(kMaxDepth) + " levels)");
    Value v;
    const char c = peek();
    if (c == '"' || c == '\'') {
      if (peek(1) == c && peek(2) == c)
        fail("multi-line strings are not part of a recording's header");
      v.kind = Value::Kind::String;
      v.text = c == '"' ? basicString() : literalString();
    } else if (c == '[') {
      v.kind = Value::Kind::Array;
      ++m_i;
      for (blank(); peek() != ']';) {
        if (end())
          fail("an array is not closed with ']'");
        v.items.push_back(value(depth + 1));
        blank();
        if (peek() == ',') {
          ++m_i;
          blank();
        } else if (peek() != ']') {
          fail(end() ? "an array is not closed with ']'" : "expected ',' or ']' in an array");
        }
      }
      ++m_i;
    } else if (c == '{') {
      v.kind = Value::Kind::Table;
      ++m_i;
      spaces();
      std::set<std::string> seen;
      while (peek() != '}') {
        const std::string key = keyAndEquals();
        if (!seen.insert(key).second)
          fail("key '" + key + "' defined twice in an inline table");
        v.fields.emplace_back(key, value(depth + 1));
        spaces();
        if (peek() == ',') {
          ++m_i;
          spaces();
          if (peek() == '}')
            fail("a comma before '}' in an inline table");
        } else if (peek() != '}') {
          fail("expected ',' or '}' in an inline table (on one line)");
        }
      }
      ++m_i;
    } else {
      scalar(v);
    }
    return v;
  }

  std::string basicString()
  {
    std::string out;
    for (++m_i;;) {
      if (end() || peek() == '\n' || peek() == '\r')
        fail("a string is not closed on its line");
      const char c = m_s[m_i++];
      if (c == '"')
        return out;
      if (isControl(c))
        fail("a control character in a string");
      if (c != '\\') {
        out += c;
        continue;
      }
      if (end())
        fail("a string is not closed on its line");
      const char e = m_s[m_i++];
      switch (e) {
      case 'b': out += '\b'; break;
      case 't': out += '\t'; break;
      case 'n': out += '\n'; break;
      case 'f': out += '\f'; break;
      case 'r': out += '\r'; break;
      case '"': out += '"'; break;
      case '\\': out += '\\'; break;
      case 'u':
      case 'U': {
        const std::size_t n = e == 'u' ? 4 : 8;
        unsigned long cp = 0;
        const auto res = std::from_chars(m_s.data() + m_i, m_s.data() + std::min(m_s.size(), m_i + n), cp, 16);
        if (res.ec != std::errc() || res.ptr != m_s.data() + m_i + n || (cp >= 0xd800 && cp <= 0xdfff) || cp > 0x10ffff)
          fail("\\" + std::string(1, e) + " is followed by " + std::to_string(n) + " hexadecimal digits of a Unicode "
               "scalar value");
        m_i += n;
        appendUtf8(out, cp);
        break;
      }
      default:
        fail("unknown escape '\\" + characterAt(m_s, m_i - 1) + "' in a string");
      }
    }
  }

  std::string literalString()
  {
    const std::size_t start = ++m_i;
    for (; peek() != '\''; ++m_i)
      if (end() || peek() == '\n' || peek() == '\r')
        fail("a string is not closed on its line");
      else if (isControl(peek()))
        fail("a control character in a string");
    return m_s.substr(start, m_i++ - start);
  }

  // true, false, an integer or a float
  void scalar(Value &v)
  {
    const std::size_t start = m_i;
    while (!end() && (isBareKeyChar(peek()) || peek() == '+' || peek() == '.' || peek() == ':'))
      ++m_i;
    const std::string token = m_s.substr(start, m_i - start);
    if (token.empty())
      fail(end() || peek() == '\n' ? "expected a value" : "expected a value, got '" + characterAt(m_s, m_i) + "'");
    if (token == "true" || token == "false") {
      v.kind = Value::Kind::Boolean;
      v.boolean = token == "true";
      return;
    }
    if (token.find(':') != std::string::npos ||
        (token.size() >= 10 && isDigit(token[0]) && token[4] == '-' && token[7] == '-'))
      fail("dates and times are not part of a recording's header");
    std::size_t i = token[0] == '+' || token[0] == '-' ? 1 : 0;
    const bool negative = token[0] == '-';
    const std::string body = token.substr(i);
    if (body == "inf" || body == "nan") {
      v.kind = Value::Kind::Float;
      v.number = body == "inf" ? HUGE_VAL : std::nan("");
      v.number = negative ? -v.number : v.number;
      return;
    }
    std::string clean = negative ? "-" : "";
    if (i == 0 && body.size() > 2 && body[0] == '0' && (body[1] == 'x' || body[1] == 'o' || body[1] == 'b')) {
      const int base = body[1] == 'x' ? 16 : body[1] == 'o' ? 8 : 2;
      std::string number;
      if (digits(token, 2, base, number) != token.size() || number.empty())
        fail("not a number: '" + token + "'");
      integer(v, number, base);
      return;
    }
    const std::size_t intStart = i;
    i = digits(token, i, 10, clean);
    if (i == std::string::npos || i == intStart)
      fail("not a number: '" + token + "'");
    if (token[intStart] == '0' && clean.size() - (negative ? 1 : 0) > 1)
      fail("not a number: '" + token + "' (a leading zero)");
    bool isFloat = false;
    if (i < token.size() && token[i] == '.') {
      isFloat = true;
      clean += '.';
      const std::size_t from = i + 1;
      i = digits(token, from, 10, clean);
      if (i == std::string::npos || i == from)
        fail("not a number: '" + token + "' (digits after the point)");
    }
    if (i < token.size() && (token[i] == 'e' || token[i] == 'E')) {
      isFloat = true;
      clean += 'e';
      ++i;
      if (i < token.size() && (token[i] == '+' || token[i] == '-'))
        clean += token[i++];
      const std::size_t from = i;
      i = digits(token, from, 10, clean);
      if (i == std::string::npos || i == from)
        fail("not a number: '" + token + "' (digits in the exponent)");
    }
    if (i != token.size())
      fail("not a number: '" + token + "'");
    if (!isFloat) {
      integer(v, clean, 10);
      return;
    }
    v.kind = Value::Kind::Float;
    const auto res = std::from_chars(clean.data(), clean.data() + clean.size(), v.number);
    if (res.ec == std::errc::result_out_of_range) {
      v.outOfRange = true;
      v.number = std::nan("");
    }
  }

  void integer(Value &v, const std::string &number, int base)
  {
    v.kind = Value::Kind::Integer;
    const auto res = std::from_chars(number.data(), number.data() + number.size(), v.integer, base);
    if (res.ec == std::errc::result_out_of_range)
      fail("the integer " + shortened(number) + " is beyond 64 bits");
  }

  const std::string &m_s;
  std::size_t m_i = 0, m_lineStart = 0;
  unsigned int m_line = 1;
  std::string m_table;
  std::set<std::string> m_values, m_tables, m_prefixes;
  std::vector<Entry> m_entries;
};

std::string escapedString(const std::string &text)
{
  std::string out = "\"";
  for (const char c : text) {
    if (c == '"' || c == '\\')
      out += '\\';
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) {
      char code[8];
      std::snprintf(code, sizeof code, "\\u%04x", static_cast<unsigned char>(c));
      out += code;
    } else {
      out += c;
    }
  }
  return out + "\"";
}

std::string fullText(const Value &v)
{
  switch (v.kind) {
  case Value::Kind::Integer: return std::to_string(v.integer);
  case Value::Kind::Float: return v.outOfRange ? "a float beyond a double's range" : floatText(v.number);
  case Value::Kind::Boolean: return v.boolean ? "true" : "false";
  case Value::Kind::String: return escapedString(v.text);
  case Value::Kind::Array: {
    std::string out = "[";
    for (std::size_t k = 0; k < v.items.size() && out.size() <= 60; ++k)
      out += (k ? ", " : "") + fullText(v.items[k]);
    return out + "]";
  }
  case Value::Kind::Table: {
    std::string out = "{";
    for (std::size_t k = 0; k < v.fields.size() && out.size() <= 60; ++k)
      out += (k ? ", " : "") + v.fields[k].first + " = " + fullText(v.fields[k].second);
    return out + "}";
  }
  }
  return std::string();
}
} // namespace

std::string floatText(double value)
{
  if (std::isnan(value))
    return "nan";
  if (std::isinf(value))
    return value > 0 ? "inf" : "-inf";
  std::string text = exactNumber(value);
  if (text.find_first_of(".e") == std::string::npos)
    text += ".0";
  return text;
}

std::string Value::show() const { return shortened(fullText(*this)); }

std::vector<Entry> parse(const std::string &text) { return Parser(text).document(); }
} // namespace toml
} // namespace visp_active
