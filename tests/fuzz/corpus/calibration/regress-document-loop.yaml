%YAML:1.0
---hYAML:1.0
- --
# msst
%