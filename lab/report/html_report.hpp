// report.md -> report.html, by lab/scripts/markdown_to_html.py with Debian's
// python3-markdown (the tables and fenced_code extensions, a small embedded
// style sheet). Images stay relative, as in the Markdown, so the HTML is
// written next to it.
#pragma once

#include <string>

namespace ffteleop {

// Writes the .html next to `markdown_path` (same name, .html) and returns its
// path. Throws std::runtime_error with the script's message when it fails.
std::string write_html_report(const std::string& markdown_path);

}  // namespace ffteleop
