<?xml version="1.0" encoding="UTF-8"?>
<!-- ltlens' file types: experiments (JSON with predicates and an environment) and run stores
     (SQLite databases whose application_id, at offset 68, is "LTLS"). -->
<mime-info xmlns="http://www.freedesktop.org/standards/shared-mime-info">
  <mime-type type="application/x-ltlens-experiment+json">
    <comment>ltlens experiment</comment>
    <sub-class-of type="application/json"/>
    <generic-icon name="ltlens"/>
    <glob pattern="*.ltlens.json"/>
    <magic priority="60">
      <match type="string" value="&quot;predicates&quot;" offset="0:4096">
        <match type="string" value="&quot;environment&quot;" offset="0:4096"/>
      </match>
    </magic>
  </mime-type>
  <mime-type type="application/x-ltlens-store">
    <comment>ltlens run store</comment>
    <sub-class-of type="application/vnd.sqlite3"/>
    <generic-icon name="ltlens"/>
    <magic priority="70">
      <match type="string" value="SQLite format 3" offset="0">
        <match type="big32" value="0x4C544C53" offset="68"/>
      </match>
    </magic>
  </mime-type>
</mime-info>
