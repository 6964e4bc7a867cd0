# tests: nlp
