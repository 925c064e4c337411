// Names, labels, quantities and file contents as Kubernetes objects take them, checked, for
// `wingman kube`. Each throws std::invalid_argument naming what is wrong and what is expected.
#pragma once

#include <filesystem>
#include <string>

namespace wingman::cli::kube {

/// A DNS label from `s`: lowercase, every character outside [a-z0-9-] as '-', no '-' at the ends.
std::string dns_label(const std::string& s);
/// An object name (a DNS label: pod host names and Service names are), or a clear error.
std::string object_name(const std::string& name, const std::string& why);
/// A Kubernetes label value: at most 63 of [A-Za-z0-9_.-], alphanumeric at both ends.
std::string label_value(const std::string& v, const std::string& what);
/// A resource quantity ("100m", "0.5", "128Mi", "1Gi"), or a clear error naming the option.
std::string quantity(const std::string& q, const std::string& option);
std::string read_text(const std::filesystem::path& p, const std::string& what);
/// Refuses text a ConfigMap's `data` cannot carry (it must be UTF-8).
void check_utf8(const std::string& s, const std::string& file);
std::string base64(const std::string& in);
/// The deepest folder holding both `a` and `b` (absolute, lexically normal paths).
std::filesystem::path common_folder(const std::filesystem::path& a, const std::filesystem::path& b);

}  // namespace wingman::cli::kube
