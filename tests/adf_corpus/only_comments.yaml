# expect: MissingKey 1:1
# A file with comments and nothing else holds no YAML document.
