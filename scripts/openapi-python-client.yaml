# openapi-python-client does not know text/csv: a CSV body of POST /tvi goes as bytes/str.
content_type_overrides:
  text/csv: application/octet-stream
