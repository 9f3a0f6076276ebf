// sinew report: one self-contained HTML page of a run or a study.

#include <iostream>
#include <memory>

#include "app/Commands.hpp"
#include "sinew/master/report/Report.hpp"

namespace sinew::app {

void add_report_command(CLI::App& app, Action& action) {
  struct ReportArgs {
    std::string dir, out;
  };
  auto a = std::make_shared<ReportArgs>();
  auto* cmd = app.add_subcommand(
      "report",
      "Write one self-contained HTML page of a run or a study directory: charts, the "
      "champion's network, the statistics (docs/report.md); it opens offline");
  cmd->add_option("dir", a->dir, "Run directory (runs/NAME) or study directory")->required();
  cmd->add_option("-o,--out", a->out, "HTML file to write (default: DIR/report.html)");
  cmd->final_callback([&action, a] {
    action = [a] {
      const auto r = master::write_report(a->dir, a->out);
      std::cout << "wrote " << r.file.string() << " (" << r.kind << " report, " << r.charts
                << " charts)\n";
      return 0;
    };
  });
}

}  // namespace sinew::app
