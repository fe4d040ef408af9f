# expect: 3:18 log: 'message' is not text with {key} placeholders: Single '}' encountered in format string (write '{{' and '}}' for a brace)
root:
  log: {message: "ball count} fired"}
