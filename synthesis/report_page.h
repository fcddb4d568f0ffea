#pragma once
// A single self-contained HTML page that plays each rendered WAV beside its spectrogram, with the
// text report below: every byte is embedded (base64 data URIs), so the page can be mailed or
// opened from anywhere without the files it was made from.
#include <string>
#include <vector>

namespace shellsound {

struct ReportEntry {
  std::string title, wav_path, png_path, caption;  // title and caption: plain text (escaped)
};

// Writes the page atomically. The WAV bytes are embedded as they are (a file the browser cannot
// decode shows as a failed player rather than being refused here). An inline script records
// what the browser made of the players in
//   <div id="audio-status" data-total="N" data-loaded="L" data-failed="F" data-done="true|false"
//        data-durations="d0,d1,...">
// (durations in seconds, in entry order, empty for a player that failed), so a headless browser
// can check that every sound plays. Throws InputError naming a missing or unreadable input file,
// or for an unwritable html_path.
void write_report_page(const std::string& html_path, const std::string& title, const std::vector<ReportEntry>& entries,
                       const std::string& report_markdown);

// HTML text and attribute escaping (& < > " ') and RFC 4648 base64, exposed for tests.
std::string html_escape(const std::string& text);
std::string base64_encode(const std::string& bytes);

}  // namespace shellsound
