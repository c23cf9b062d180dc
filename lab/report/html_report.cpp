#include "lab/report/html_report.hpp"

#include <filesystem>
#include <iostream>
#include <stdexcept>

#include "lab/report/figures.hpp"

namespace ffteleop {

namespace fs = std::filesystem;

std::string write_html_report(const std::string& markdown_path) {
  const std::string script = lab_script_path("markdown_to_html.py");
  const std::string html_path = fs::path(markdown_path).replace_extension(".html").string();
  const ProcessResult result =
      run_process({python_interpreter(), script, markdown_path, "--out", html_path}, true);
  std::string message = result.stderr_text;
  while (!message.empty() && (message.back() == '\n' || message.back() == ' ')) message.pop_back();
  if (result.exit_status != 0) {
    throw std::runtime_error((message.empty() ? script + ": failed" : message) + " (" +
                             markdown_path + " -> HTML, exit " +
                             std::to_string(result.exit_status) + ")");
  }
  // Warnings of a successful run (e.g. an image the report links but lacks).
  if (!message.empty()) std::cerr << message << "\n";
  return html_path;
}

}  // namespace ffteleop
