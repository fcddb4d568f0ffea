#include "synthesis/report_page.h"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include "common/atomic_file.h"
#include "common/error.h"

namespace shellsound {
namespace {

std::string read_bytes(const std::string& path, const std::string& what) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw InputError("report page: " + what + " " + path + " does not exist (or is not a file)",
                     "render it first, or fix the path");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError("report page: " + what + " " + path + " cannot be opened", "check its permissions");
  std::ostringstream bytes;
  bytes << in.rdbuf();
  if (in.bad()) throw InputError("report page: " + what + " " + path + " cannot be read", "check the file");
  return bytes.str();
}

// Records each player's outcome in #audio-status. A player may already have its metadata (or
// its error) before this script runs, when the page is parsed in chunks, so the current state is
// checked as well as listened to. A duration that is not finite counts as a failure: the
// browser could not tell how long the sound is, so it cannot have decoded the header.
const char* const kStatusScript = R"JS(
(function () {
  var status = document.getElementById('audio-status');
  var players = Array.prototype.slice.call(document.querySelectorAll('audio'));
  var outcome = players.map(function () { return ''; });
  var durations = players.map(function () { return ''; });
  function update() {
    var loaded = 0, failed = 0;
    outcome.forEach(function (o) { if (o === 'loaded') loaded++; else if (o === 'failed') failed++; });
    status.setAttribute('data-total', String(players.length));
    status.setAttribute('data-loaded', String(loaded));
    status.setAttribute('data-failed', String(failed));
    status.setAttribute('data-durations', durations.join(','));
    status.setAttribute('data-done', loaded + failed === players.length ? 'true' : 'false');
    status.textContent = loaded + ' of ' + players.length + ' sounds playable' +
        (failed ? ', ' + failed + ' failed to load' : '');
  }
  players.forEach(function (a, i) {
    function settle(o) {
      if (outcome[i]) return;
      outcome[i] = o;
      if (o === 'loaded') durations[i] = String(a.duration);
      a.closest('section').setAttribute('data-audio', o);
      update();
    }
    function metadata() { settle(isFinite(a.duration) && a.duration > 0 ? 'loaded' : 'failed'); }
    a.addEventListener('loadedmetadata', metadata);
    a.addEventListener('error', function () { settle('failed'); });
    if (a.error) settle('failed');
    else if (a.readyState >= 1) metadata();
  });
  update();
})();
)JS";

const char* const kStyle = R"CSS(
body { font-family: sans-serif; margin: 2em auto; max-width: 1700px; padding: 0 1em; color: #222; }
section { margin: 2em 0; padding-bottom: 1em; border-bottom: 1px solid #ccc; }
section img { display: block; max-width: 100%; margin: 0.5em 0; }
section audio { width: 100%; max-width: 640px; }
section[data-audio="failed"] audio { outline: 3px solid #c00; }
#audio-status { font-size: 0.9em; color: #555; }
pre { background: #f6f6f6; padding: 1em; overflow-x: auto; white-space: pre-wrap; }
code { background: #f0f0f0; padding: 0 0.2em; border-radius: 2px; }
pre code { background: none; padding: 0; }
.report { overflow-x: auto; }
.report table { border-collapse: collapse; margin: 0.5em 0 1.5em; font-size: 0.9em; }
.report th, .report td { border: 1px solid #bbb; padding: 0.25em 0.6em; text-align: left; vertical-align: top; }
.report th { background: #e8e8e8; }
.report tbody tr:nth-child(even) { background: #f7f7f7; }
.report .num { text-align: right; font-variant-numeric: tabular-nums; }
)CSS";

// ---- Markdown ------------------------------------------------------------------------------

std::string trim(const std::string& s) {
  const size_t a = s.find_first_not_of(" \t"), b = s.find_last_not_of(" \t");
  return a == std::string::npos ? "" : s.substr(a, b - a + 1);
}

int indent_of(const std::string& line) {
  int n = 0;
  for (char c : line) {
    if (c == ' ') ++n;
    else if (c == '\t') n += 4;
    else break;
  }
  return n;
}

// Inline spans: `code` (its text as it is) and **strong**; everything else escaped.
std::string inline_html(const std::string& text) {
  std::string out;
  for (size_t i = 0; i < text.size();) {
    if (text[i] == '`') {
      const size_t end = text.find('`', i + 1);
      if (end != std::string::npos) {
        out += "<code>" + html_escape(text.substr(i + 1, end - i - 1)) + "</code>";
        i = end + 1;
        continue;
      }
    }
    if (text.compare(i, 2, "**") == 0) {
      const size_t end = text.find("**", i + 2);
      if (end != std::string::npos && end > i + 2) {
        out += "<strong>" + inline_html(text.substr(i + 2, end - i - 2)) + "</strong>";
        i = end + 2;
        continue;
      }
    }
    out += html_escape(std::string(1, text[i]));
    ++i;
  }
  return out;
}

// A pipe-table row's cells: the outer pipes dropped, split at the pipes that are neither
// escaped (\|, which becomes |) nor inside a `code` span, each cell trimmed.
std::vector<std::string> table_cells(const std::string& line) {
  std::string row = trim(line);
  if (!row.empty() && row.front() == '|') row.erase(0, 1);
  if (!row.empty() && row.back() == '|' && (row.size() < 2 || row[row.size() - 2] != '\\')) row.pop_back();
  std::vector<std::string> cells(1);
  bool code = false;
  for (size_t i = 0; i < row.size(); ++i) {
    const char c = row[i];
    if (c == '\\' && i + 1 < row.size() && row[i + 1] == '|') {
      cells.back() += '|';
      ++i;
    } else if (c == '`') {
      code = !code;
      cells.back() += c;
    } else if (c == '|' && !code) {
      cells.emplace_back();
    } else {
      cells.back() += c;
    }
  }
  for (std::string& cell : cells) cell = trim(cell);
  return cells;
}

bool is_table_row(const std::string& line) { return trim(line).rfind('|', 0) == 0; }

// The row under a table's header: every cell dashes with optional colons (|---|:--:|--:|).
bool is_delimiter_row(const std::string& line) {
  if (!is_table_row(line)) return false;
  static const std::regex cell(":?-+:?");
  for (const std::string& c : table_cells(line))
    if (!std::regex_match(c, cell)) return false;
  return true;
}

bool is_numeric(const std::string& cell) {
  static const std::regex number("[-+]?([0-9]+(\\.[0-9]*)?|\\.[0-9]+)([eE][-+]?[0-9]+)?");
  return std::regex_match(cell, number);
}

bool is_heading(const std::string& line) {
  size_t n = 0;
  while (n < line.size() && line[n] == '#') ++n;
  return n >= 1 && n <= 6 && (n == line.size() || line[n] == ' ');
}

bool is_bullet(const std::string& line) {
  const std::string t = trim(line);
  return indent_of(line) < 2 && t.size() >= 2 && (t[0] == '-' || t[0] == '*' || t[0] == '+') && t[1] == ' ';
}

bool is_fence(const std::string& line) { return trim(line).rfind("```", 0) == 0; }

// Indented by two or more spaces: kept as preformatted text (the report's object summaries
// align their columns with spaces).
bool is_indented(const std::string& line) { return !trim(line).empty() && indent_of(line) >= 2; }

std::string table_html(const std::vector<std::string>& lines, size_t& i) {
  const std::vector<std::string> header = table_cells(lines[i]);
  std::vector<std::string> align;
  for (const std::string& d : table_cells(lines[i + 1])) {
    const bool left = d.front() == ':', right = d.back() == ':';
    align.push_back(left && right ? "center" : right ? "right" : left ? "left" : "");
  }
  align.resize(header.size());
  std::vector<std::vector<std::string>> body;
  for (i += 2; i < lines.size() && is_table_row(lines[i]); ++i) {
    body.push_back(table_cells(lines[i]));
    body.back().resize(header.size());  // missing cells are empty, extra ones dropped
  }
  // A column of numbers (every non-empty body cell one) is right-aligned, header included.
  std::vector<bool> numeric(header.size(), false);
  for (size_t c = 0; c < header.size(); ++c) {
    bool any = false, all = true;
    for (const auto& row : body)
      if (!row[c].empty()) any = true, all = all && is_numeric(row[c]);
    numeric[c] = any && all;
  }
  auto cell = [&](const char* tag, const std::string& text, size_t column) {
    std::string attributes;
    if (!align[column].empty()) attributes = " style=\"text-align:" + align[column] + "\"";
    else if (numeric[column]) attributes = " class=\"num\"";
    return std::string("<") + tag + attributes + ">" + inline_html(text) + "</" + tag + ">";
  };
  std::string out = "<table>\n<thead>\n<tr>";
  for (size_t c = 0; c < header.size(); ++c) out += cell("th", header[c], c);
  out += "</tr>\n</thead>\n<tbody>\n";
  for (const auto& row : body) {
    out += "<tr>";
    for (size_t c = 0; c < row.size(); ++c) out += cell("td", row[c], c);
    out += "</tr>\n";
  }
  return out + "</tbody>\n</table>\n";
}

}  // namespace

std::string html_escape(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&#39;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string base64_encode(const std::string& bytes) {
  static const char alphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const unsigned v = unsigned((unsigned char)bytes[i]) << 16 | unsigned((unsigned char)bytes[i + 1]) << 8 |
                       unsigned((unsigned char)bytes[i + 2]);
    out += alphabet[v >> 18];
    out += alphabet[(v >> 12) & 63];
    out += alphabet[(v >> 6) & 63];
    out += alphabet[v & 63];
  }
  if (i < bytes.size()) {
    const bool two = i + 1 < bytes.size();
    const unsigned v = unsigned((unsigned char)bytes[i]) << 16 | (two ? unsigned((unsigned char)bytes[i + 1]) << 8 : 0u);
    out += alphabet[v >> 18];
    out += alphabet[(v >> 12) & 63];
    out += two ? alphabet[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

std::string markdown_to_html(const std::string& markdown) {
  std::vector<std::string> lines;
  std::istringstream in(markdown);
  for (std::string line; std::getline(in, line);) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    lines.push_back(line);
  }
  auto starts_block = [&](size_t i) {
    return is_heading(lines[i]) || is_bullet(lines[i]) || is_fence(lines[i]) || is_indented(lines[i]) ||
           (is_table_row(lines[i]) && i + 1 < lines.size() && is_delimiter_row(lines[i + 1]));
  };
  std::string out;
  for (size_t i = 0; i < lines.size();) {
    const std::string& line = lines[i];
    if (trim(line).empty()) {
      ++i;
    } else if (is_fence(line)) {
      std::string code;
      for (++i; i < lines.size() && !is_fence(lines[i]); ++i) code += lines[i] + "\n";
      if (i < lines.size()) ++i;  // the closing fence
      out += "<pre><code>" + html_escape(code) + "</code></pre>\n";
    } else if (is_heading(line)) {
      size_t level = 0;
      while (line[level] == '#') ++level;
      std::string text = trim(line.substr(level));
      const size_t last = text.find_last_not_of('#');  // a closing run of #s after a space
      if (last == std::string::npos) text.clear();
      else if (last + 1 < text.size() && text[last] == ' ') text.resize(last);
      const std::string tag = "h" + std::to_string(std::min<size_t>(6, level + 1));
      out += "<" + tag + ">" + inline_html(trim(text)) + "</" + tag + ">\n";
      ++i;
    } else if (is_table_row(line) && i + 1 < lines.size() && is_delimiter_row(lines[i + 1])) {
      out += table_html(lines, i);
    } else if (is_bullet(line)) {
      out += "<ul>\n";
      while (i < lines.size() && is_bullet(lines[i])) {
        std::string item = trim(lines[i]).substr(2);
        // Continuation lines: indented, and not themselves a new block.
        for (++i; i < lines.size() && is_indented(lines[i]) && !is_bullet(lines[i]); ++i) item += " " + trim(lines[i]);
        out += "<li>" + inline_html(trim(item)) + "</li>\n";
      }
      out += "</ul>\n";
    } else if (is_indented(line)) {
      std::string text;
      for (; i < lines.size() && !trim(lines[i]).empty() && (is_indented(lines[i]) || indent_of(lines[i]) > 0); ++i)
        text += lines[i] + "\n";
      out += "<pre>" + html_escape(text) + "</pre>\n";
    } else {
      std::string text = trim(line);
      for (++i; i < lines.size() && !trim(lines[i]).empty() && !starts_block(i); ++i) text += " " + trim(lines[i]);
      out += "<p>" + inline_html(text) + "</p>\n";
    }
  }
  return out;
}

void write_report_page(const std::string& html_path, const std::string& title, const std::vector<ReportEntry>& entries,
                       const std::string& report_markdown) {
  // Every input is read before anything is written, so a missing file leaves no page behind.
  std::ostringstream body;
  for (size_t n = 0; n < entries.size(); ++n) {
    const ReportEntry& e = entries[n];
    const std::string label = "entry " + std::to_string(n + 1) + " (" + e.title + ")";
    const std::string wav = read_bytes(e.wav_path, label + " WAV");
    const std::string png = read_bytes(e.png_path, label + " spectrogram PNG");
    body << "<section>\n<h2>" << html_escape(e.title) << "</h2>\n"
         << "<audio controls preload=\"auto\" src=\"data:audio/wav;base64," << base64_encode(wav) << "\"></audio>\n"
         << "<img alt=\"spectrogram of " << html_escape(e.title) << "\" src=\"data:image/png;base64,"
         << base64_encode(png) << "\">\n";
    if (!e.caption.empty()) body << "<p>" << html_escape(e.caption) << "</p>\n";
    body << "</section>\n";
  }

  std::ostringstream page;
  page << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>" << html_escape(title)
       << "</title>\n<style>" << kStyle << "</style>\n</head>\n<body>\n<h1>" << html_escape(title) << "</h1>\n"
       << "<div id=\"audio-status\" data-total=\"" << entries.size()
       << "\" data-loaded=\"0\" data-failed=\"0\" data-done=\"false\" data-durations=\"\">loading sounds</div>\n"
       << body.str();
  if (!report_markdown.empty()) page << "<div class=\"report\">\n" << markdown_to_html(report_markdown) << "</div>\n";
  page << "<script>" << kStatusScript << "</script>\n</body>\n</html>\n";
  const std::string html = page.str();

  write_text_atomically(html_path, html);
}

}  // namespace shellsound
