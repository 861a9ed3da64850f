"""What a run answers, for people: the headline answers drawn from results.json
(answers), numbers with units (units), and the HTML page (page, detail)."""
