// Tests of svg_document: escaping, well-formed output (parsed by VTK's XML parser), file output.
#include <bcid/metrics/svg_document.hpp>

#include <bcid/core/error.hpp>

#include <gtest/gtest.h>
#include <vtkSmartPointer.h>
#include <vtkXMLDataElement.h>
#include <vtkXMLDataParser.h>

#include <filesystem>
#include <fstream>
#include <sstream>

namespace bcid::metrics {
namespace {

namespace fs = std::filesystem;

TEST(FigureSvgDocument, EscapesAndParses) {
    EXPECT_EQ(xml_escape("a<b & \"c\" > 'd'"), "a&lt;b &amp; &quot;c&quot; &gt; &apos;d&apos;");
    SvgDocument svg(300, 200);
    svg.line(0, 0, 10, 10, R"(stroke="black")");
    svg.rect(1, 2, 3, 4, R"(fill="red")");
    svg.text(5, 6, "e < 5 % & rising", 12, "middle", "", -90);
    const std::string text = svg.str();
    auto parser = vtkSmartPointer<vtkXMLDataParser>::New();
    std::istringstream stream(text);
    parser->SetStream(&stream);
    ASSERT_EQ(parser->Parse(), 1) << text;
    vtkXMLDataElement* root = parser->GetRootElement();
    EXPECT_STREQ(root->GetName(), "svg");
    EXPECT_STREQ(root->GetAttribute("width"), "300");
    EXPECT_STREQ(root->GetAttribute("height"), "200");
    EXPECT_EQ(root->GetNumberOfNestedElements(), 4);  // background, line, rect, text
    EXPECT_NE(text.find("rotate(-90.0"), std::string::npos);
}

TEST(FigureSvgDocument, WritesTheFileOrNamesIt) {
    const fs::path dir = fs::temp_directory_path() / "bcid_test_svg_document";
    fs::create_directories(dir);
    write_text_file(dir / "a.svg", "<svg/>\n");
    std::ifstream in(dir / "a.svg");
    std::string content((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    EXPECT_EQ(content, "<svg/>\n");
    fs::remove_all(dir);
    try {
        write_text_file("/nonexistent-bcid-dir/a.svg", "x");
        FAIL();
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("/nonexistent-bcid-dir/a.svg"), std::string::npos);
    }
}

}  // namespace
}  // namespace bcid::metrics
