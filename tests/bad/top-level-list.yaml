# tests/bad: the document is a list, not a map
- points
- links
