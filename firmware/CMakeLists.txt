# firmware: the jumptrack program (issue 3 onwards).
