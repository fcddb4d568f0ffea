#pragma once
// A single self-contained HTML page that plays each rendered WAV beside its spectrogram, with the
// Markdown report below rendered as HTML: every byte is embedded (base64 data URIs), so the page
// can be mailed or opened from anywhere without the files it was made from.
#include <string>
#include <vector>

namespace shellsound {

struct ReportEntry {
  std::string title, wav_path, png_path, caption;  // title and caption: plain text (escaped)
};

// Writes the page atomically, the report inside <div class="report"> (see markdown_to_html).
// The WAV bytes are embedded as they are (a file the browser cannot decode shows as a failed
// player rather than being refused here). An inline script records what the browser made of
// the players in
//   <div id="audio-status" data-total="N" data-loaded="L" data-failed="F" data-done="true|false"
//        data-durations="d0,d1,...">
// (durations in seconds, in entry order, empty for a player that failed), so a headless browser
// can check that every sound plays. Throws InputError naming a missing or unreadable input file,
// or for an unwritable html_path.
void write_report_page(const std::string& html_path, const std::string& title, const std::vector<ReportEntry>& entries,
                       const std::string& report_markdown);

// The subset of Markdown the reports use, as HTML: headings one level down (# is <h2>, under the
// page's <h1>; ###### stays <h6>); pipe tables (a header row, a |---| delimiter row, whose
// colons set the columns' alignment, then body rows) as <table> with <thead>/<th> and
// <tbody>/<td>, the cells of a column of plain numbers (its header too) in class "num"
// (right-aligned), a row's missing cells empty and extra ones dropped, \| a literal pipe;
// "- ", "* " or "+ " bullets as <ul>; ``` fences as <pre><code>; runs of lines indented by two
// or more spaces as <pre>, their spacing kept (the object summaries align columns with
// spaces); other runs of lines as <p>; inline `code` and **strong**. Every piece of text goes
// through html_escape, so raw HTML in the Markdown shows as text.
std::string markdown_to_html(const std::string& markdown);

// HTML text and attribute escaping (& < > " ') and RFC 4648 base64, exposed for tests.
std::string html_escape(const std::string& text);
std::string base64_encode(const std::string& bytes);

}  // namespace shellsound
