#include "io/sample_reader.hpp"

#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>

#include "io/format_error.hpp"
#include "io/input_limits.hpp"
#include "io/whole_file.hpp"

namespace accelcal::io {

namespace {

constexpr std::size_t kMinColumns = 4;   // t ax ay az
constexpr std::size_t kTempColumns = 5;  // + temperature
constexpr std::size_t kGyroColumns = 7;  // t ax ay az gx gy gz
constexpr std::size_t kMaxColumns = 8;   // + temperature

bool is_layout(std::size_t n) {
  return n == kMinColumns || n == kTempColumns || n == kGyroColumns || n == kMaxColumns;
}
bool has_gyro_columns(std::size_t n) {
  return n >= kGyroColumns;
}
bool has_temp_column(std::size_t n) {
  return n == kTempColumns || n == kMaxColumns;
}
constexpr const char* kLayouts =
    "t, ax, ay, az, optionally gx, gy, gz, and optionally a temperature";

bool is_blank(char c) {
  return c == ' ' || c == '\t' || c == '\r';
}
bool is_delimiter(char c) {
  return c == ',' || c == ';';
}
bool ends_field(const char* p, const char* end) {
  return p == end || is_blank(*p) || is_delimiter(*p) || *p == '#';
}

std::string_view token_at(const char* p, const char* end) {
  const char* q = p;
  while (!ends_field(q, end))
    ++q;
  return {p, static_cast<std::size_t>(q - p)};
}

std::string quoted(std::string_view s) {
  constexpr std::size_t kShown = 24;
  std::string out = "'";
  out.append(s.substr(0, kShown));
  if (s.size() > kShown)
    out += "...";
  return out + "'";
}

std::string column_list(std::size_t n) {
  switch (n) {
    case kMinColumns:
      return "4 columns (t, ax, ay, az)";
    case kTempColumns:
      return "5 columns (t, ax, ay, az, temperature)";
    case kGyroColumns:
      return "7 columns (t, ax, ay, az, gx, gy, gz)";
    default:
      return "8 columns (t, ax, ay, az, gx, gy, gz, temperature)";
  }
}

// One line of text split into fields; positions kept for messages.
struct LineCursor {
  std::string_view source;
  std::size_t line = 0;
  const char* begin = nullptr;
  const char* end = nullptr;

  std::size_t column(const char* p) const { return static_cast<std::size_t>(p - begin) + 1; }
  [[noreturn]] void fail(const char* p, const std::string& what) const {
    throw FormatError(std::string(source), line, column(p), what);
  }
};

// Parses "# units: X" comments; ignores every other comment.
std::optional<InputUnits> units_comment(const LineCursor& c, const char* hash) {
  std::string_view rest(hash + 1, static_cast<std::size_t>(c.end - hash - 1));
  while (!rest.empty() && is_blank(rest.front()))
    rest.remove_prefix(1);
  constexpr std::string_view kKey = "units:";
  if (rest.substr(0, kKey.size()) != kKey)
    return std::nullopt;
  rest.remove_prefix(kKey.size());
  while (!rest.empty() && is_blank(rest.front()))
    rest.remove_prefix(1);
  while (!rest.empty() && is_blank(rest.back()))
    rest.remove_suffix(1);
  auto units = input_units_from_string(std::string(rest));
  if (!units) {
    c.fail(rest.data(), "unknown units " + quoted(rest) + " (expected g, mps2, counts or raw)");
  }
  return units;
}

std::vector<std::string> header_names(const LineCursor& c) {
  std::vector<std::string> names;
  const char* p = c.begin;
  while (p != c.end && *p != '#') {
    if (is_blank(*p) || is_delimiter(*p)) {
      ++p;
      continue;
    }
    const std::string_view name = token_at(p, c.end);
    names.emplace_back(name);
    p += name.size();
  }
  if (!is_layout(names.size())) {
    c.fail(c.begin,
           "header line has " + std::to_string(names.size()) + " columns; expected " + kLayouts);
  }
  return names;
}

// Reads the numeric fields of a data line into `out`; returns how many there were, or fails at
// the first bad one (or at the first field beyond `expected` when that is known).
std::size_t parse_fields(const LineCursor& c, std::size_t expected,
                         std::array<double, kMaxColumns>& out,
                         std::array<const char*, kMaxColumns>& starts) {
  std::size_t n = 0;
  const char* p = c.begin;
  bool after_delimiter = false;
  const std::size_t limit = expected != 0 ? expected : kMaxColumns;
  for (;;) {
    while (p != c.end && is_blank(*p))
      ++p;
    if (p == c.end || *p == '#') {
      if (after_delimiter)
        c.fail(p, "empty field after the last separator");
      break;
    }
    if (is_delimiter(*p))
      c.fail(p, "empty field (two separators in a row)");
    if (n == limit) {
      c.fail(p, "too many columns: expected " + column_list(limit) +
                    (expected != 0 ? " as on the first line" : ""));
    }
    const char* field = p;
    const char* number = *p == '+' ? p + 1 : p;
    double value = 0.0;
    const auto [next, ec] = std::from_chars(number, c.end, value);
    if (ec == std::errc::result_out_of_range) {
      c.fail(field, "number out of range: " + quoted(token_at(field, c.end)));
    }
    if (ec != std::errc() || !ends_field(next, c.end)) {
      c.fail(field, "expected a number, got " + quoted(token_at(field, c.end)));
    }
    if (!std::isfinite(value)) {
      c.fail(field, "expected a finite number, got " + quoted(token_at(field, c.end)));
    }
    out[n] = value;
    starts[n] = field;
    ++n;
    p = next;
    while (p != c.end && is_blank(*p))
      ++p;
    after_delimiter = p != c.end && is_delimiter(*p);
    if (after_delimiter)
      ++p;
  }
  return n;
}

// Faults in the pages of a freshly reserved buffer with one madvise call instead of one page
// fault per 4 KiB (expensive in a VM). A hint only: kernels before 5.14 ignore it.
template <typename T>
void prefault(std::vector<T>& v) {
#ifdef MADV_POPULATE_WRITE
  const long page = ::sysconf(_SC_PAGESIZE);
  if (page <= 0 || v.capacity() * sizeof(T) < static_cast<std::size_t>(page) * 16)
    return;
  const auto begin = reinterpret_cast<std::uintptr_t>(v.data());
  const auto end = begin + v.capacity() * sizeof(T);
  const auto first = begin & ~(static_cast<std::uintptr_t>(page) - 1);
  // Errors are ignored: the pages then fault in one by one as usual.
  (void)::madvise(reinterpret_cast<void*>(first), end - first, MADV_POPULATE_WRITE);
#else
  (void)v;
#endif
}

}  // namespace

SampleFile parse_samples(std::string_view text, const std::string& source) {
  SampleFile file;
  file.source = source;
  // One exact reservation (counting newlines is ~20x cheaper than parsing).
  // A data line takes at least 8 bytes ("0 0 0 0\n"), so blank lines (20 MB of newlines) do
  // not reserve 44 bytes each.
  const std::size_t max_lines =
      std::min(static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n')) + 1,
               text.size() / 8 + 1);
  file.samples.reserve(max_lines);
  file.lines.reserve(max_lines);
  prefault(file.samples);
  // The gyro columns are known only at the first data line; reserved then.
  prefault(file.lines);
  std::size_t expected = 0;  // columns per line, fixed by the header or the first data line
  std::size_t expected_line = 0;
  bool header_allowed = true;

  LineCursor c{source, 0, nullptr, nullptr};
  const char* p = text.data();
  const char* const text_end = text.data() + text.size();
  std::array<double, kMaxColumns> v{};
  std::array<const char*, kMaxColumns> starts{};
  while (p < text_end) {
    const void* nl = std::memchr(p, '\n', static_cast<std::size_t>(text_end - p));
    const char* line_end = nl != nullptr ? static_cast<const char*>(nl) : text_end;
    c.line += 1;
    c.begin = p;
    c.end = line_end;
    p = line_end + 1;

    const char* first = c.begin;
    while (first != c.end && is_blank(*first))
      ++first;
    if (first == c.end)
      continue;
    if (*first == '#') {
      if (auto units = units_comment(c, first))
        file.units = units;
      continue;
    }
    if (header_allowed) {
      header_allowed = false;
      double ignored = 0.0;
      const char* number = *first == '+' ? first + 1 : first;
      if (std::from_chars(number, c.end, ignored).ec == std::errc::invalid_argument) {
        file.column_names = header_names(c);
        expected = file.column_names.size();
        expected_line = c.line;
        if (has_gyro_columns(expected))
          file.gyro.reserve(max_lines);
        continue;
      }
    }
    const std::size_t n = parse_fields(c, expected, v, starts);
    if (expected == 0) {
      if (n < kMinColumns) {
        c.fail(c.end, "too few columns: got " + std::to_string(n) + ", expected " + kLayouts);
      }
      if (!is_layout(n)) {
        c.fail(starts[n - 1],
               std::to_string(n) + " columns: expected " + kLayouts + " (4, 5, 7 or 8 columns)");
      }
      expected = n;
      expected_line = c.line;
      if (has_gyro_columns(expected))
        file.gyro.reserve(max_lines);
    } else if (n != expected) {
      c.fail(c.end, "too few columns: got " + std::to_string(n) + ", expected " +
                        column_list(expected) + " as on line " + std::to_string(expected_line));
    }
    if (!file.samples.empty() && v[0] < file.samples.back().t_s) {
      c.fail(starts[0], "time goes backwards: " + std::string(token_at(starts[0], c.end)) +
                            " s after " + std::to_string(file.samples.back().t_s) + " s");
    }
    Sample& s = file.samples.emplace_back();
    s.t_s = v[0];
    s.v = Eigen::Vector3d(v[1], v[2], v[3]);
    if (has_gyro_columns(expected))
      file.gyro.emplace_back(v[4], v[5], v[6]);
    if (has_temp_column(expected)) {
      const std::size_t col = expected - 1;
      s.temp_c = v[col];
      // The MPU6050's operating range: anything else is a unit mix-up (Kelvin, raw counts).
      if (s.temp_c < -40.0 || s.temp_c > 85.0)
        c.fail(starts[col], "temperature (column " + std::to_string(expected) + ") out of range: " +
                                quoted(token_at(starts[col], c.end)) + " (expected -40 to 85 C)");
    }
    file.lines.push_back(static_cast<std::uint32_t>(c.line));
  }
  if (file.samples.empty()) {
    throw FormatError(source, "",
                      text.empty() ? "no samples: the input is empty"
                                   : "no samples: only comments, blank lines or a header");
  }
  file.has_temperature = has_temp_column(expected);
  return file;
}

SampleFile read_samples(const std::string& path) {
  if (MappedFile::can_map(path)) {
    const MappedFile mapped(path, kMaxSampleFileBytes);
    return parse_samples(mapped.text(), path);
  }
  const std::string content = read_whole_file(path, kMaxSampleFileBytes);
  return parse_samples(content, path == "-" ? "<stdin>" : path);
}

}  // namespace accelcal::io
