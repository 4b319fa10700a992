// SPDX-License-Identifier: BSD-3-Clause
// Sensor mappings (imu/io/SensorMapping.h). The OpenSense XML is read with libxml2.
#include "imu/io/SensorMapping.h"

#include "imu/base/EntryList.h"
#include "imu/base/Error.h"
#include "imu/base/FileIO.h"
#include "imu/base/Text.h"
#include "imu/base/TrackedPoints.h"

#include <libxml/parser.h>
#include <libxml/tree.h>

#include <algorithm>

namespace imu
{
namespace io
{

namespace
{
[[noreturn]] void fail(
  const std::string& file, std::size_t line, std::size_t col, const std::string& msg)
{
  throw imu::Error::at(file, line, col, msg);
}

std::string trimmed(std::string_view s)
{
  return std::string(text::trim(s));
}
} // namespace

namespace
{
// Adds one entry; the reason it cannot be used, or "".
std::string addMappingEntry(
  SensorMapping& m, std::string id, const std::string& point, std::size_t line)
{
  if (!id.empty() && id.front() == '_')
  {
    id.erase(id.begin());
  }
  const std::string p = canonicalTrackedPoint(point);
  const auto& known = trackedPointNames(true);
  if (std::find(known.begin(), known.end(), p) == known.end())
  {
    std::string list;
    for (const auto& k : known)
    {
      list += (list.empty() ? "" : ", ") + k;
    }
    return "'" + text::printable(point) + "' (sensor " + text::printable(id) +
      ") is not a tracked point; known: " + list + " (and OpenSense's <body>_imu names)";
  }
  if (m.points.count(id))
  {
    return "sensor " + text::printable(id) + " is mapped twice (first on line " +
      std::to_string(m.lines[id]) + ")";
  }
  for (const auto& [otherId, otherPoint] : m.points)
  {
    if (otherPoint == p)
    {
      return "the tracked point " + p + " is given to sensors " + otherId + " and " +
        text::printable(id);
    }
  }
  m.points[id] = p;
  m.lines[id] = line;
  return {};
}
} // namespace

SensorMapping readSensorMapping(const std::string& path)
{
  SensorMapping m;
  m.source = path;
  std::string text;
  try
  {
    text = io::readRegularFile(path, 16u << 20);
  }
  catch (const std::exception& e)
  {
    fail(path, 0, 0, e.what());
  }
  if (text::trim(text).rfind("<", 0) == 0)
  {
    // OpenSense's Xsens/APDM DataReaderSettings: <ExperimentalSensor name="_<id>"><name_in_model>
    xmlDocPtr doc = xmlReadMemory(text.data(), static_cast<int>(text.size()), path.c_str(), nullptr,
      XML_PARSE_NONET | XML_PARSE_NOERROR | XML_PARSE_NOWARNING);
    if (!doc)
    {
      const xmlError* err = xmlGetLastError();
      fail(path, err ? static_cast<std::size_t>(err->line) : 0, 0,
        "not well-formed XML" +
          (err && err->message ? ": " + trimmed(err->message) : std::string()));
    }
    std::vector<xmlNodePtr> stack = { xmlDocGetRootElement(doc) };
    std::string problem;
    std::size_t problemLine = 0;
    while (!stack.empty() && problem.empty())
    {
      xmlNodePtr n = stack.back();
      stack.pop_back();
      for (xmlNodePtr c = n ? n->children : nullptr; c; c = c->next)
      {
        if (c->type == XML_ELEMENT_NODE)
        {
          stack.push_back(c);
        }
      }
      if (!n || n->type != XML_ELEMENT_NODE ||
        xmlStrcmp(n->name, reinterpret_cast<const xmlChar*>("ExperimentalSensor")) != 0)
      {
        continue;
      }
      xmlChar* name = xmlGetProp(n, reinterpret_cast<const xmlChar*>("name"));
      std::string id = name ? reinterpret_cast<const char*>(name) : "";
      xmlFree(name);
      std::string model;
      for (xmlNodePtr c = n->children; c; c = c->next)
      {
        if (c->type == XML_ELEMENT_NODE &&
          xmlStrcmp(c->name, reinterpret_cast<const xmlChar*>("name_in_model")) == 0)
        {
          xmlChar* content = xmlNodeGetContent(c);
          model = content ? trimmed(reinterpret_cast<const char*>(content)) : "";
          xmlFree(content);
        }
      }
      problemLine = static_cast<std::size_t>(xmlGetLineNo(n));
      if (id.empty() || id == "_" || model.empty())
      {
        problem = "an ExperimentalSensor without a name or name_in_model";
        break;
      }
      problem = addMappingEntry(m, id, model, problemLine);
    }
    xmlFreeDoc(doc);
    if (!problem.empty())
    {
      fail(path, problemLine, 0, problem);
    }
    if (m.points.empty())
    {
      fail(path, 0, 0,
        "no ExperimentalSensor entries (OpenSense's XsensDataReaderSettings or "
        "APDMDataReaderSettings)");
    }
    return m;
  }
  std::size_t lineNo = 0, at = 0;
  while (at <= text.size())
  {
    std::size_t end = text.find('\n', at);
    if (end == std::string::npos)
    {
      end = text.size();
    }
    std::string line = text.substr(at, end - at);
    at = end + 1;
    ++lineNo;
    const auto hash = line.find('#');
    if (hash != std::string::npos)
    {
      line.erase(hash);
    }
    for (const auto& e : text::parseEntries(line))
    {
      const std::string& id = e.key;
      if (!e.assignment || id.empty() || id == "_" || e.value.empty())
      {
        fail(path, lineNo, e.at.column,
          "'" + text::printable(e.text) + "' is not 'device id=tracked point'");
      }
      const std::string problem = addMappingEntry(m, id, e.value, lineNo);
      if (!problem.empty())
      {
        fail(path, lineNo, e.at.column, problem);
      }
    }
    if (end == text.size())
    {
      break;
    }
  }
  return m;
}

} // namespace io
} // namespace imu
