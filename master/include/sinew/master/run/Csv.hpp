#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace sinew::master {

// A CSV file as the master writes them (generations.csv, summary.csv, ...):
// a header line, then rows of comma-separated cells, no quoting.
struct CsvTable {
  std::filesystem::path file;  // where it was read from, for errors
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;

  // The index of a column, or -1.
  int column(const std::string& name) const;
  // The cell as a number; 0 when the column or the cell is missing or empty.
  // Throws sinew::Error naming the file, row and column if the cell is not
  // a number.
  double number(std::size_t row, const std::string& name) const;
};

// Splits one line at commas; a trailing comma gives a last empty cell.
std::vector<std::string> split_csv_line(const std::string& line);

// Reads a CSV file. Throws sinew::Error naming the file if it cannot be opened.
CsvTable read_csv(const std::filesystem::path& file);

// The shortest text that reads back as the same double, for a CSV cell;
// append_csv_number adds it to `out` without a string of its own.
std::string csv_number(double v);
void append_csv_number(std::string& out, double v);

}  // namespace sinew::master
