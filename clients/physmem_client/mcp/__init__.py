"""PhysMem as an MCP server (needs the ``mcp`` extra): ``physmem_client.mcp.server`` builds it,
``physmem_client.mcp.cli`` runs it over stdio or streamable HTTP."""
