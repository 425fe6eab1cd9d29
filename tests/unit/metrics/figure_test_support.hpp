// Shared helpers of the figure tests: parsing SVG text with VTK's XML parser, counting markup.
#pragma once

#include <gtest/gtest.h>
#include <vtkSmartPointer.h>
#include <vtkXMLDataElement.h>
#include <vtkXMLDataParser.h>

#include <sstream>
#include <string>

namespace bcid::metrics::test {

/// Number of occurrences of `needle` in `text`.
inline int count(const std::string& text, const std::string& needle) {
    int n = 0;
    for (size_t at = text.find(needle); at != std::string::npos; at = text.find(needle, at + 1))
        ++n;
    return n;
}

/// Parses `svg`; fails the test unless it is well-formed XML with an <svg> root of the size.
inline void expect_svg_of_size(const std::string& svg, int width, int height) {
    auto parser = vtkSmartPointer<vtkXMLDataParser>::New();
    std::istringstream stream(svg);
    parser->SetStream(&stream);
    ASSERT_EQ(parser->Parse(), 1) << "not well-formed XML";
    vtkXMLDataElement* root = parser->GetRootElement();
    ASSERT_NE(root, nullptr);
    EXPECT_STREQ(root->GetName(), "svg");
    EXPECT_EQ(std::string(root->GetAttribute("width")), std::to_string(width));
    EXPECT_EQ(std::string(root->GetAttribute("height")), std::to_string(height));
}

}  // namespace bcid::metrics::test
