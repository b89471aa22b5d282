# openapi-python-client reads JSON, form and binary bodies only: the service's CSV and WAV bodies
# go as bytes (application/octet-stream), and the OpenMetrics text of GET /metrics as text.
content_type_overrides:
  text/csv: application/octet-stream
  audio/wav: application/octet-stream
  application/openmetrics-text: text/plain
