#include "synthesis/report_page.h"

#include <filesystem>
#include <fstream>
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
section img { display: block; max-width: 100%; margin: 0.5em 0; image-rendering: pixelated; }
section audio { width: 100%; max-width: 640px; }
section[data-audio="failed"] audio { outline: 3px solid #c00; }
#audio-status { font-size: 0.9em; color: #555; }
pre { background: #f6f6f6; padding: 1em; overflow-x: auto; white-space: pre-wrap; }
)CSS";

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
  if (!report_markdown.empty()) page << "<h2>Report</h2>\n<pre>" << html_escape(report_markdown) << "</pre>\n";
  page << "<script>" << kStatusScript << "</script>\n</body>\n</html>\n";
  const std::string html = page.str();

  write_text_atomically(html_path, html);
}

}  // namespace shellsound
