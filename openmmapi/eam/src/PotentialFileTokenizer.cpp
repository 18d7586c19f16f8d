/* openmm-density: the words and numbers of a LAMMPS potential file, with line numbers.
 * Licensed under the MIT licence (see LICENSE). */

#include "PotentialFileTokenizer.h"
#include "openmm/OpenMMException.h"
#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>

using namespace DensityPlugin;
using OpenMM::OpenMMException;
using std::string;
using std::vector;

PotentialFileTokenizer::PotentialFileTokenizer(const string& path) : path(path), lineNumber(0), ignoredValues(0) {
    input.open(path.c_str());
    if (!input)
        throw OpenMMException("EAM potential file " + quoted(path) + ": cannot open it for reading");
}

void PotentialFileTokenizer::skipLine(const string& what) {
    string line;
    if (!std::getline(input, line))
        fail(lineNumber + 1, "the file ends where " + what + " was expected");
    lineNumber++;
}

vector<PotentialFileTokenizer::Word> PotentialFileTokenizer::nextWords(int count, const string& what) {
    vector<Word> words;
    while ((int) words.size() < count || words.empty()) {
        std::stringstream s;
        s << "the file ends while reading " << what << " (expected " << count << " entries, found " << words.size() << ")";
        splitInto(nextLine(s.str()), words);
    }
    return words;
}

void PotentialFileTokenizer::nextTable(vector<double>& values, int count, const string& what) {
    values.clear();
    // The count is the file's own (its header): a damaged one may claim billions of values in
    // a short file, so room for them is not taken up front (the vector grows as values come).
    values.reserve(std::min(count, 4096));
    vector<Word> words;
    while ((int) values.size() < count) {
        std::stringstream s;
        s << "the file ends while reading " << what << ": expected " << count << " values, found " << values.size()
          << " (the table is truncated)";
        const string& line = nextLine(s.str());
        words.clear();
        splitInto(line, words);
        for (size_t k = 0; k < words.size(); k++) {
            if ((int) values.size() == count) {
                ignoredValues += words.size() - k;
                break;
            }
            values.push_back(toDouble(words[k], "a number of " + what));
        }
    }
}

long long PotentialFileTokenizer::countRemainingWords() {
    long long count = 0;
    string line;
    vector<Word> words;
    while (std::getline(input, line)) {
        lineNumber++;
        words.clear();
        splitInto(line, words);
        count += words.size();
    }
    return count;
}

long long PotentialFileTokenizer::getNumIgnoredValues() const {
    return ignoredValues;
}

double PotentialFileTokenizer::toDouble(const Word& w, const string& what) const {
    const char* begin = w.text.c_str();
    char* end;
    errno = 0;
    double v = std::strtod(begin, &end);
    bool plain = true;
    for (char c : w.text)
        plain &= (std::isdigit((unsigned char) c) || c == '+' || c == '-' || c == '.' || c == 'e' || c == 'E');
    if (end == begin || *end != '\0' || !plain || !std::isfinite(v) || errno == ERANGE)
        fail(w.line, "expected " + what + ", found " + quoted(w.text));
    return v;
}

int PotentialFileTokenizer::toInt(const Word& w, const string& what) const {
    const char* begin = w.text.c_str();
    char* end;
    errno = 0;
    long v = std::strtol(begin, &end, 10);
    if (end == begin || *end != '\0' || errno == ERANGE || v > 1000000000L || v < -1000000000L)
        fail(w.line, "expected " + what + " (an integer), found " + quoted(w.text));
    return (int) v;
}

void PotentialFileTokenizer::fail(int line, const string& message) const {
    std::stringstream s;
    s << "EAM potential file " << quoted(path) << ", line " << line << ": " << message;
    throw OpenMMException(s.str());
}

namespace {
/** The length of the well-formed UTF-8 sequence of more than one byte at text[i], or 0. */
size_t utf8SequenceLength(const string& text, size_t i) {
    unsigned char c = text[i];
    size_t length;
    unsigned char low = 0x80, high = 0xbf;   // the allowed range of the second byte
    if (c >= 0xc2 && c <= 0xdf)
        length = 2;
    else if (c >= 0xe0 && c <= 0xef) {
        length = 3;
        if (c == 0xe0)
            low = 0xa0;    // no overlong forms
        if (c == 0xed)
            high = 0x9f;   // no surrogates
    }
    else if (c >= 0xf0 && c <= 0xf4) {
        length = 4;
        if (c == 0xf0)
            low = 0x90;
        if (c == 0xf4)
            high = 0x8f;   // nothing above U+10FFFF
    }
    else
        return 0;
    if (i + length > text.size())
        return 0;
    for (size_t k = 1; k < length; k++) {
        unsigned char next = text[i + k];
        if (next < (k == 1 ? low : 0x80) || next > (k == 1 ? high : 0xbf))
            return 0;
    }
    return length;
}
} // namespace

string PotentialFileTokenizer::quoted(const string& text) {
    // Python turns an exception's message into str: a byte that is not UTF-8 would leave it empty.
    string result = "'";
    for (size_t i = 0; i < text.size(); i++) {
        unsigned char c = text[i];
        size_t length = c >= 0x80 ? utf8SequenceLength(text, i) : 0;
        if (length > 0) {
            result += text.substr(i, length);
            i += length - 1;
        }
        else if (c >= 0x20 && c < 0x7f)
            result += (char) c;
        else {
            char escape[8];
            std::snprintf(escape, sizeof(escape), "\\x%02x", c);
            result += escape;
        }
    }
    return result + "'";
}

const string& PotentialFileTokenizer::nextLine(const string& endMessage) {
    if (!std::getline(input, current))
        fail(lineNumber + 1, endMessage);
    lineNumber++;
    return current;
}

void PotentialFileTokenizer::splitInto(const string& line, vector<Word>& words) const {
    string text = line.substr(0, line.find('#'));
    std::istringstream in(text);
    string w;
    while (in >> w)
        words.push_back(Word{w, lineNumber});
}
