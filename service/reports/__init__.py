"""Renderers: the one place that turns an inspection, a tolerance class or an admissibility
check into text for people or documents for other systems.

Pure presentation: data in (the dicts ``core`` returns, or a ``ToleranceClass``), text out;
no I/O, no HTTP, no argparse. The ``jawqc`` commands and the routers call these, so the CLI
and the API render alike. Today: :mod:`service.reports.to_text` (readable summaries) and
:mod:`service.reports.to_json` (the JSON documents). The CSV, PDF and QIF 3 Results renderers
of the reports issue land here beside them (``to_csv.py``, ``to_pdf.py``, ``to_qif.py``);
pictures stay in :mod:`service.figures`.

Per-inspection reports (issue 13): :mod:`service.reports.context` gathers what a report shows
(``ReportContext``: the result JSON, the overlay data, the class, serial/station/operator/lot,
part and design names) and holds the registry ``REPORT_FORMATS`` (pdf, csv, qif: media type,
extension, renderer) from which the routes ``/v1/inspections/{id}/report.*`` and
``jawqc inspect --format`` derive their lists; :mod:`service.reports.to_csv` (one row per
characteristic), :mod:`service.reports.to_pdf` (the A4 page to sign, reportlab, vector
overlay) and :mod:`service.reports.to_qif` (QIF 3.0 Results, valid against the official
schema) render one context to bytes. The disposition itself is computed in core
(:mod:`core.scan.disposition`); the renderers only show it.
"""
