#include "sinew/master/run/Csv.hpp"

#include <algorithm>
#include <charconv>
#include <fstream>
#include <sstream>

#include "sinew/common/Error.hpp"

namespace sinew::master {

int CsvTable::column(const std::string& name) const {
  const auto it = std::find(header.begin(), header.end(), name);
  return it == header.end() ? -1 : static_cast<int>(it - header.begin());
}

double CsvTable::number(std::size_t row, const std::string& name) const {
  const int c = column(name);
  if (c < 0 || static_cast<std::size_t>(c) >= rows[row].size() || rows[row][c].empty())
    return 0.0;
  const std::string& cell = rows[row][c];
  double v = 0.0;
  const auto [end, ec] = std::from_chars(cell.data(), cell.data() + cell.size(), v);
  if (ec != std::errc() || end != cell.data() + cell.size())
    throw Error(file.string() + ": row " + std::to_string(row + 1) + ", column " + name + ": '" +
                cell + "' is not a number");
  return v;
}

std::vector<std::string> split_csv_line(const std::string& line) {
  std::vector<std::string> out;
  std::string cell;
  std::stringstream s(line);
  while (std::getline(s, cell, ','))
    out.push_back(cell);
  if (!line.empty() && line.back() == ',')
    out.emplace_back();
  return out;
}

void append_csv_number(std::string& out, double v) {
  char buf[32];
  const auto [ptr, ec] = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, ptr);
}

std::string csv_number(double v) {
  std::string out;
  append_csv_number(out, v);
  return out;
}

CsvTable read_csv(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in)
    throw Error(file.string() + ": cannot open");
  CsvTable t;
  t.file = file;
  std::string line;
  std::getline(in, line);
  t.header = split_csv_line(line);
  while (std::getline(in, line)) {
    if (!line.empty())
      t.rows.push_back(split_csv_line(line));
  }
  return t;
}

}  // namespace sinew::master
