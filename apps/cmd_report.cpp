/// `dem report DIR`: a self-contained HTML page (figures embedded) and a Markdown twin for a
/// run folder (series.csv and the measure files of `[output] measures = true`) or a sweep
/// folder (sweep.csv), with plots drawn by gnuplot.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "commands.hpp"
#include "core/error.hpp"
#include "core/io/files.hpp"
#include "core/scenes/sweep.hpp"
#include "gnuplot.hpp"
#include "run_loop.hpp"

namespace dem::app {

namespace {

namespace fs = std::filesystem;

/// A CSV file of a header and rows of cells (RFC 4180 quoting, as dem sweep writes a value with commas).
struct Table {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  int column(const std::string& name) const {
    for (std::size_t k = 0; k < header.size(); ++k)
      if (header[k] == name) return static_cast<int>(k);
    return -1;
  }
  /// Cell as a number (NaN when empty or not a number).
  static double number(const std::string& cell) {
    if (cell.empty()) return std::nan("");
    char* end = nullptr;
    const double v = std::strtod(cell.c_str(), &end);
    return end && *end == '\0' ? v : std::nan("");
  }
};

Table readCsv(const fs::path& p) {
  Table t;
  std::ifstream in(p);
  std::string line;
  if (std::getline(in, line)) t.header = csvSplit(line);
  while (std::getline(in, line))
    if (!line.empty()) t.rows.push_back(csvSplit(line));
  return t;
}

std::string base64(const std::string& bytes) {
  static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  for (std::size_t i = 0; i < bytes.size(); i += 3) {
    unsigned v = static_cast<unsigned char>(bytes[i]) << 16;
    if (i + 1 < bytes.size()) v |= static_cast<unsigned char>(bytes[i + 1]) << 8;
    if (i + 2 < bytes.size()) v |= static_cast<unsigned char>(bytes[i + 2]);
    out += k[(v >> 18) & 63];
    out += k[(v >> 12) & 63];
    out += i + 1 < bytes.size() ? k[(v >> 6) & 63] : '=';
    out += i + 2 < bytes.size() ? k[v & 63] : '=';
  }
  return out;
}

std::string htmlEscaped(const std::string& s) {
  std::string out;
  for (char c : s) out += c == '<' ? "&lt;" : c == '>' ? "&gt;" : c == '&' ? "&amp;" : std::string(1, c);
  return out;
}

/// The page as it is assembled: Markdown and HTML side by side.
class Page {
 public:
  Page(const fs::path& dir, std::string title) : dir_(dir), title_(std::move(title)) { md_ = "# " + title_ + "\n\n"; }
  void heading(const std::string& h) {
    md_ += "## " + h + "\n\n";
    html_ += "<h2>" + htmlEscaped(h) + "</h2>\n";
  }
  void paragraph(const std::string& p) {
    md_ += p + "\n\n";
    html_ += "<p>" + htmlEscaped(p) + "</p>\n";
  }
  /// A table of rows of cells, the first row the header.
  void table(const std::vector<std::vector<std::string>>& rows) {
    if (rows.empty()) return;
    html_ += "<table>\n";
    for (std::size_t r = 0; r < rows.size(); ++r) {
      md_ += "|";
      html_ += "<tr>";
      for (const std::string& c : rows[r]) {
        md_ += " " + c + " |";
        html_ += (r == 0 ? "<th>" : "<td>") + htmlEscaped(c) + (r == 0 ? "</th>" : "</td>");
      }
      md_ += "\n";
      html_ += "</tr>\n";
      if (r == 0) {
        md_ += "|";
        for (std::size_t k = 0; k < rows[0].size(); ++k) md_ += " --- |";
        md_ += "\n";
      }
    }
    md_ += "\n";
    html_ += "</table>\n";
  }
  /// An image file under dir: linked from the Markdown, embedded in the HTML.
  void image(const fs::path& file, const std::string& caption) {
    const std::string rel = fs::relative(file, dir_).string();
    md_ += "![" + caption + "](" + rel + ")\n\n";
    html_ += "<figure><img src=\"data:image/png;base64," + base64(readWholeFile(file.string())) + "\" alt=\"" +
             htmlEscaped(caption) + "\"><figcaption>" + htmlEscaped(caption) + "</figcaption></figure>\n";
  }
  void video(const fs::path& file) {
    const std::string rel = fs::relative(file, dir_).string();
    md_ += "Video: [" + rel + "](" + rel + ")\n\n";
    html_ += "<video controls src=\"" + htmlEscaped(rel) + "\" width=\"640\"></video>\n";
  }
  std::string markdown() const { return md_; }
  std::string html() const {
    return "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>" + htmlEscaped(title_) +
           "</title>\n<style>body{font-family:sans-serif;max-width:1100px;margin:2em auto;padding:0 1em}"
           "table{border-collapse:collapse}td,th{border:1px solid #bbb;padding:2px 8px;text-align:right}"
           "img{max-width:100%}figure{margin:1em 0}</style></head><body>\n<h1>" +
           htmlEscaped(title_) + "</h1>\n" + html_ + "</body></html>\n";
  }

 private:
  fs::path dir_;
  std::string title_, md_, html_;
};

/// Draws `plot` (gnuplot commands after the terminal and output lines) into the PNG `file`.
void draw(const ScratchDir& scratch, const fs::path& file, const std::string& plot) {
  const std::string script =
      fmt::format("set terminal pngcairo size 900,560 noenhanced font 'sans,10'\nset output {}\nset grid\n{}\n",
                  gnuplotQuoted(file.string()), plot);
  runGnuplot(scratch.write(file.stem().string() + ".gp", script),
             fmt::format("dem report: {}", file.filename().string()));
}

std::string fmtCell(const std::string& v) {
  const double x = Table::number(v);
  return std::isfinite(x) ? fmt::format("{:.4g}", x) : (v.empty() || v == "null" ? "-" : v);
}

void runReport(const fs::path& dir, const fs::path& plots, Page& page, const ScratchDir& scratch) {
  if (fs::exists(dir / "measures.json")) {
    const std::string path = (dir / "measures.json").string();
    const std::map<std::string, std::string> json = flatJsonNumbers(readWholeFile(path), path);
    auto value = [&](const char* key) {
      const auto it = json.find(key);
      return it == json.end() ? std::string() : it->second;
    };
    page.heading("Measures");
    auto v = [&](const char* key) { return fmtCell(value(key)); };
    page.table({{"measure", "value"},
                {"grains placed", v("grains_placed")},
                {"grains discharged", v("grains_exited")},
                {"grains above the outlet at the end", v("grains_above_outlet")},
                {"blocked (stalled at the end)", value("blocked") == "1" ? "yes" : "no"},
                {"flow rate, grains/s", v("flow_rate_grains_per_s")},
                {"flow rate, kg/s", v("flow_rate_kg_per_s")},
                {"residence time, mean s", v("residence_mean_s")},
                {"residence time, spread s", v("residence_spread_s")},
                {"FIFO index (gamma: 1 strict, 0 random)", v("fifo_index")},
                {"cross-batch pairs out of order", v("fifo_out_of_order")},
                {"Lacey mixing index at the end", v("lacey_final")}});
  }
  if (fs::exists(dir / "series.csv")) {
    draw(scratch, plots / "discharge.png",
         fmt::format("set datafile separator ','\nset key autotitle columnhead\nset xlabel 'time, s'\nset ylabel "
                     "'grains discharged'\n"
                     "plot {} using 'time_s':'discharged' with lines lw 2 title 'discharged'",
                     gnuplotQuoted((dir / "series.csv").string())));
    page.heading("Discharge");
    page.image(plots / "discharge.png", "Grains discharged against time (series.csv)");
  }
  if (fs::exists(dir / "residence.csv")) {
    const Table t = readCsv(dir / "residence.csv");
    // One data block per batch (gnuplot's index), in the scratch folder.
    std::string data;
    std::vector<std::string> tags;
    for (const auto& r : t.rows) {
      if (r.size() < 4) continue;
      if (tags.empty() || tags.back() != r[0]) {
        if (!tags.empty()) data += "\n\n";
        tags.push_back(r[0]);
      }
      data += fmt::format("{} {}\n", 0.5 * (Table::number(r[1]) + Table::number(r[2])), r[3]);
    }
    if (!tags.empty()) {
      const std::string file = scratch.write("residence.dat", data);
      std::string plot = "set xlabel 'residence time (exit - fill), s'\nset ylabel 'grains per bin'\nplot ";
      for (std::size_t k = 0; k < tags.size(); ++k)
        plot += fmt::format("{}{} index {} using 1:2 with histeps lw 2 title 'batch {}'", k ? ", " : "",
                            gnuplotQuoted(file), k, tags[k]);
      draw(scratch, plots / "residence.png", plot);
      page.heading("Residence time");
      page.image(plots / "residence.png", "Residence-time distribution per fill batch (residence.csv)");
    }
  }
  if (fs::exists(dir / "mixing.csv") && readCsv(dir / "mixing.csv").rows.size() > 0) {
    draw(scratch, plots / "mixing.png",
         fmt::format(
             "set datafile separator ','\nset xlabel 'time, s'\nset ylabel 'Lacey index (0 segregated, 1 random)'\n"
             "set yrange [-0.05:1.05]\nplot {} using 1:2 with linespoints lw 2 pt 7 title 'whole bed'",
             gnuplotQuoted((dir / "mixing.csv").string())));
    page.heading("Mixing");
    page.paragraph(
        "Each grain is labelled by the half it was in at the release (Fig. 4), or by its size where the scene "
        "sets output.mixing_by = \"size\"; Lacey's index over square cells.");
    page.image(plots / "mixing.png", "Lacey's mixing index of the labels against time (mixing.csv)");
    const Table rows = readCsv(dir / "mixing_rows.csv");
    if (!rows.rows.empty()) {
      const std::string last = rows.rows.back()[0];
      std::string data;
      for (const auto& r : rows.rows)
        if (r.size() >= 4 && r[0] == last && !r[3].empty())
          data += fmt::format("{} {}\n", 0.5 * (Table::number(r[1]) + Table::number(r[2])), r[3]);
      if (!data.empty()) {
        draw(scratch, plots / "mixing_height.png",
             fmt::format("set xlabel 'Lacey index'\nset ylabel 'height, m'\nset xrange [-0.05:1.05]\n"
                         "plot {} using 2:1 with linespoints lw 2 pt 7 title 't = {} s'",
                         gnuplotQuoted(scratch.write("rows.dat", data)), fmtCell(last)));
        page.image(plots / "mixing_height.png", "Lacey's index per row of cells at the last sample (mixing_rows.csv)");
      }
    }
  }
  // Pictures dem run drew: --figures PNGs (in the folder or a subfolder) and videos.
  std::vector<fs::path> figures, videos;
  for (const fs::directory_entry& e : fs::recursive_directory_iterator(dir)) {
    if (!e.is_regular_file() || e.path().parent_path() == plots) continue;
    const std::string name = e.path().filename().string();
    if (e.path().extension() == ".png" && (name.rfind("fig3_", 0) == 0 || name.rfind("fig4_", 0) == 0))
      figures.push_back(e.path());
    if (e.path().extension() == ".mp4") videos.push_back(e.path());
  }
  std::sort(figures.begin(), figures.end());
  if (!figures.empty() || !videos.empty()) page.heading("Figures");
  for (const fs::path& f : figures)
    page.image(f, f.filename().string().rfind("fig3_", 0) == 0
                      ? "Fig. 3 style: fill batches as colour layers (" + f.filename().string() + ")"
                      : "Fig. 4 style: left/right halves (" + f.filename().string() + ")");
  for (const fs::path& v : videos) page.video(v);
}

/// The columns of sweep.csv before `seed`/`status`: the swept fields.
std::vector<std::string> sweepAxes(const Table& t) {
  std::vector<std::string> axes;
  for (const std::string& h : t.header) {
    if (h == "seed" || h == "status") break;
    axes.push_back(h);
  }
  return axes;
}

void sweepReport(const fs::path& dir, const fs::path& plots, Page& page, const ScratchDir& scratch) {
  const Table t = readCsv(dir / "sweep.csv");
  const std::vector<std::string> axes = sweepAxes(t);
  const int status = t.column("status"), blocked = t.column("blocked"), flow = t.column("flow_rate_grains_per_s");
  if (axes.empty() || status < 0)
    throw Error(fmt::format("dem report {}: sweep.csv has no swept fields or no status column", dir.string()));
  // Mean over seeds: one group per combination of the axes' values.
  struct Group {
    std::vector<std::string> key;
    int runs = 0, ok = 0;
    double blocked = 0, flow = 0;
    int flowRuns = 0;
  };
  std::map<std::vector<std::string>, Group> groups;
  for (const auto& r : t.rows) {
    if (r.size() < t.header.size()) continue;
    std::vector<std::string> key(r.begin(), r.begin() + static_cast<std::ptrdiff_t>(axes.size()));
    Group& g = groups[key];
    g.key = key;
    ++g.runs;
    if (r[static_cast<std::size_t>(status)] != "ok") continue;
    ++g.ok;
    if (blocked >= 0) g.blocked += Table::number(r[static_cast<std::size_t>(blocked)]) > 0.5 ? 1.0 : 0.0;
    const double f = flow >= 0 ? Table::number(r[static_cast<std::size_t>(flow)]) : std::nan("");
    if (std::isfinite(f)) g.flow += f, ++g.flowRuns;
  }
  page.heading("Sweep");
  page.paragraph(fmt::format("{} runs over {} settings of {}; each row the mean over its seeds.", t.rows.size(),
                             groups.size(), fmt::join(axes, ", ")));
  std::vector<std::vector<std::string>> rows;
  std::vector<std::string> head(axes);
  for (const char* h : {"runs", "ok", "blocked fraction", "flow rate, grains/s"}) head.push_back(h);
  rows.push_back(head);
  for (const auto& [key, g] : groups) {
    std::vector<std::string> row = key;
    row.push_back(std::to_string(g.runs));
    row.push_back(std::to_string(g.ok));
    row.push_back(g.ok ? fmt::format("{:.2f}", g.blocked / g.ok) : "-");
    row.push_back(g.flowRuns ? fmt::format("{:.4g}", g.flow / g.flowRuns) : "-");
    rows.push_back(row);
  }
  page.table(rows);

  // Where a field's values go on a plot axis: the values themselves where every one is a
  // number, else their places 0, 1, ... with the values as tic labels ("remove", "move").
  struct AxisPlaces {
    std::map<std::string, std::string> at;
    std::string tics;  // "set xtics (...)" body, empty for numbers
  };
  auto placesOf = [&](std::size_t axis) {
    AxisPlaces a;
    std::set<std::string> values;
    for (const auto& [key, g] : groups) values.insert(key[axis]);
    const bool numbers =
        std::all_of(values.begin(), values.end(), [](const std::string& v) { return std::isfinite(Table::number(v)); });
    int k = 0;
    for (const std::string& v : values) {
      a.at[v] = numbers ? v : std::to_string(k);
      if (!numbers) a.tics += fmt::format("{}{} {}", k ? ", " : "", gnuplotQuoted(v), k);
      ++k;
    }
    return a;
  };
  const AxisPlaces across = placesOf(0);
  const AxisPlaces up = axes.size() > 1 ? placesOf(1) : AxisPlaces{};
  const std::string tics = (across.tics.empty() ? "" : "set xtics (" + across.tics + ")\n") +
                           (up.tics.empty() ? "" : "set ytics (" + up.tics + ")\n");

  // Maps: the first axis across, the second up (or the blocked fraction up with one axis), one
  // panel per value of the remaining axes.
  std::map<std::vector<std::string>, std::string> blockData;
  std::map<std::vector<std::string>, std::map<std::string, std::string>> flowData;  // [rest][second axis value]
  for (const auto& [key, g] : groups) {
    if (!g.ok) continue;
    std::vector<std::string> rest(key.begin() + std::min<std::ptrdiff_t>(2, static_cast<std::ptrdiff_t>(key.size())),
                                  key.end());
    const std::string x = across.at.at(key[0]),
                      y = key.size() > 1 ? up.at.at(key[1]) : fmt::format("{}", g.blocked / g.ok);
    blockData[rest] += fmt::format("{} {} {}\n", x, y, g.blocked / g.ok);
    if (g.flowRuns) flowData[rest][key.size() > 1 ? key[1] : "all"] += fmt::format("{} {}\n", x, g.flow / g.flowRuns);
  }
  int panel = 0;
  for (const auto& [rest, data] : blockData) {
    std::string title = axes.size() > 2 ? "" : "all";
    for (std::size_t k = 0; k < rest.size(); ++k)
      title += fmt::format("{}{} = {}", k ? ", " : "", axes[k + 2], rest[k]);
    const fs::path png = plots / fmt::format("blockage_{}.png", panel);
    const std::string file = scratch.write(fmt::format("block_{}.dat", panel), data);
    if (axes.size() > 1)
      draw(scratch, png,
           fmt::format("{}set xlabel {}\nset ylabel {}\nset cblabel 'blocked fraction'\nset cbrange [0:1]\nset palette "
                       "defined (0 '#2c7bb6', 0.5 '#ffffbf', 1 '#d7191c')\n"
                       "set offsets graph 0.08, graph 0.08, graph 0.08, graph 0.08\nset title {}\n"
                       "plot {} using 1:2:3 with points pt 5 ps 4 palette notitle, '' using 1:2:(sprintf('%.2f',$3)) "
                       "with labels offset 0,1.6 notitle",
                       tics, gnuplotQuoted(axes[0]), gnuplotQuoted(axes[1]), gnuplotQuoted("blockage: " + title),
                       gnuplotQuoted(file)));
    else
      draw(scratch, png,
           fmt::format("{}set xlabel {}\nset ylabel 'blocked fraction'\nset yrange [-0.05:1.05]\nset title {}\nplot {} "
                       "using 1:3 with linespoints lw 2 pt 7 notitle",
                       tics, gnuplotQuoted(axes[0]), gnuplotQuoted("blockage: " + title), gnuplotQuoted(file)));
    page.image(png, "Blocked fraction of the seeds (" + title + ")");
    if (flowData.count(rest)) {
      // One data block per value of the second axis (gnuplot's index), one line each.
      std::string blocks, plot;
      std::size_t block = 0;
      for (const auto& [value, lines] : flowData[rest]) blocks += (block++ ? "\n\n" : "") + lines;
      const std::string ffile = scratch.write(fmt::format("flow_{}.dat", panel), blocks);
      block = 0;
      for (const auto& [value, lines] : flowData[rest]) {
        plot += fmt::format("{}{} index {} using 1:2 with linespoints lw 2 pt 7 title {}", block ? ", " : "",
                            gnuplotQuoted(ffile), block,
                            gnuplotQuoted(axes.size() > 1 ? axes[1] + " = " + value : std::string("all runs")));
        ++block;
      }
      const fs::path fpng = plots / fmt::format("flow_{}.png", panel);
      draw(scratch, fpng,
           fmt::format("{}set xlabel {}\nset ylabel 'flow rate, grains/s'\nset offsets graph 0.05, graph 0.05, 0, 0\n"
                       "set title {}\nplot {}",
                       across.tics.empty() ? "" : "set xtics (" + across.tics + ")\n", gnuplotQuoted(axes[0]),
                       gnuplotQuoted("flow rate: " + title), plot));
      page.image(fpng, "Flow rate against " + axes[0] + " (" + title + ")");
    }
    ++panel;
  }
}

void report(const std::string& dirName) {
  const fs::path dir(dirName);
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw Error(fmt::format("dem report {}: not a folder", dirName));
  const bool sweep = fs::exists(dir / "sweep.csv"), run = fs::exists(dir / "series.csv");
  if (!sweep && !run)
    throw Error(fmt::format(
        "dem report {}: neither series.csv (a dem run folder) nor sweep.csv (a dem sweep folder) is there", dirName));
  if (!onPath("gnuplot")) throw Error("dem report needs gnuplot, which is not on PATH (Debian package gnuplot-nox)");
  if (!folderWritable(dir)) throw Error(fmt::format("dem report {}: folder is not writable", dirName));
  const fs::path plots = dir / "report";
  fs::create_directories(plots, ec);
  if (ec) throw Error(fmt::format("dem report {}: cannot make {}: {}", dirName, plots.string(), ec.message()));
  const ScratchDir scratch("dem-report", "dem report " + dirName);
  Page page(dir, "dem report: " + fs::absolute(dir).lexically_normal().filename().string());
  if (sweep)
    sweepReport(dir, plots, page, scratch);
  else
    runReport(dir, plots, page, scratch);
  writeFileAtomically((dir / "report.md").string(), page.markdown());
  writeFileAtomically((dir / "report.html").string(), page.html());
  std::printf("wrote %s/report.html (self-contained), %s/report.md and its plots in %s/\n", dirName.c_str(),
              dirName.c_str(), plots.string().c_str());
}

}  // namespace

void addReportCommands(CLI::App& app) {
  auto dir = std::make_shared<std::string>();
  CLI::App* r = app.add_subcommand(
      "report", "HTML and Markdown report of a run or sweep folder: measures, plots (gnuplot), figures");
  r->add_option("dir", *dir, "A dem run --out folder or a dem sweep --out folder")->required();
  r->callback([dir]() { report(*dir); });
}

}  // namespace dem::app
